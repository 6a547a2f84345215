#include "irradiance_points.hpp"

#include "kd_tree_leaf_sizes.hpp"
#include "../sampling/rng.hpp"

#include <algorithm>

namespace pm::detail {

IrradiancePoints::IrradiancePoints() : m_tree(std::vector<glm::vec3>{}) {}

IrradiancePoints::IrradiancePoints(const std::vector<IrradiancePoint>& points, std::uint64_t seed)
    : m_tree(std::vector<glm::vec3>{}) {
    std::vector<glm::vec3> positions(points.size());
    float largest = 0.0f;
    for (std::size_t i = 0; i < points.size(); ++i) {
        positions[i] = points[i].position;
        largest = std::max({largest, points[i].irradiance.x, points[i].irradiance.y, points[i].irradiance.z});
    }
    m_code = RelativeRgb32(largest);
    std::vector<std::uint32_t> slot_to_input;
    m_tree = KdTree(positions, &slot_to_input, kIrradianceLeafSize);
    m_points.resize(points.size());
    m_radius.resize(points.size());
    for (std::size_t slot = 0; slot < points.size(); ++slot) {
        const std::uint32_t input = slot_to_input[slot];
        Rng rng(seed, RngDomain::irradiance_rounding, input);
        const glm::vec3 dither(rng.uniform()); // one for all channels: grey stays grey
        m_points[slot] = {encode_octahedral(points[input].normal),
                          m_code.encode(points[input].irradiance, dither)};
        m_radius[slot] = points[input].radius;
    }
}

std::size_t IrradiancePoints::bytes() const {
    return sizeof(*this) - sizeof(KdTree) + m_tree.bytes() + m_points.capacity() * sizeof(Packed) +
           m_radius.capacity() * sizeof(float);
}

} // namespace pm::detail
