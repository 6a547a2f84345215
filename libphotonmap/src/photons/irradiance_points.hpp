#pragma once
// Irradiance precomputed at every stride-th global photon (Christensen 1999):
// a kd-tree over the points (it holds their positions) and, in its slot
// order, each point's packed normal and irradiance: 8 bytes beside the tree
// instead of a 36-byte record. The irradiance is rounded stochastically
// (shared_exponent.hpp), so it stays unbiased.
#include "kd_tree.hpp"
#include "octahedral.hpp"
#include "shared_exponent.hpp"

#include <cstdint>
#include <vector>

namespace pm::detail {

struct IrradiancePoint {
    glm::vec3 position;
    glm::vec3 normal;
    glm::vec3 irradiance; // W/m^2, from the global map
    float radius = 0.0f;  // of the estimate's disc: where later passes of progressive rendering start
};

class IrradiancePoints {
public:
    IrradiancePoints(); // empty
    // points[i] is dithered by Rng(seed, RngDomain::irradiance_rounding, i).
    IrradiancePoints(const std::vector<IrradiancePoint>& points, std::uint64_t seed);

    std::size_t size() const { return m_points.size(); }
    const KdTree& tree() const { return m_tree; }
    glm::vec3 normal(std::uint32_t slot) const { return decode_octahedral(m_points[slot].normal); }
    glm::vec3 irradiance(std::uint32_t slot) const { return m_code.decode(m_points[slot].irradiance); }
    float radius(std::uint32_t slot) const { return m_radius[slot]; }
    std::size_t bytes() const;

private:
    struct Packed {
        std::uint32_t normal;
        std::uint32_t irradiance;
    };
    KdTree m_tree;
    std::vector<Packed> m_points;
    std::vector<float> m_radius; // in slot order
    RelativeRgb32 m_code; // relative to the largest irradiance
};

} // namespace pm::detail
