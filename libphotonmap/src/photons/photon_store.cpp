#include "photon_store.hpp"

#include <oneapi/tbb/parallel_for.h>

#include <algorithm>

namespace pm::detail {

namespace {

std::vector<glm::vec3> positions_of(const std::vector<Photon>& photons) {
    std::vector<glm::vec3> p(photons.size());
    for (std::size_t i = 0; i < photons.size(); ++i) p[i] = photons[i].position;
    return p;
}

float largest_channel(const std::vector<Photon>& photons) {
    float m = 0.0f;
    for (const Photon& ph : photons) m = std::max({m, ph.power.x, ph.power.y, ph.power.z});
    return m;
}

} // namespace

PhotonStore::PhotonStore() : m_tree(std::vector<glm::vec3>{}) {}

PhotonStore::PhotonStore(const std::vector<Photon>& photons, std::uint64_t seed, RngDomain domain,
                         std::vector<std::uint32_t>* slot_of_input, int leaf_size)
    : m_tree(std::vector<glm::vec3>{}), m_power(largest_channel(photons)) {
    std::vector<std::uint32_t> slot_to_input;
    m_tree = KdTree(positions_of(photons), &slot_to_input, leaf_size);
    if (slot_of_input) {
        slot_of_input->assign(photons.size(), 0);
        for (std::size_t slot = 0; slot < slot_to_input.size(); ++slot) (*slot_of_input)[slot_to_input[slot]] = std::uint32_t(slot);
    }
    m_photons.resize(photons.size());
    oneapi::tbb::parallel_for(oneapi::tbb::blocked_range<std::size_t>(0, photons.size(), 4096), [&](auto range) {
        for (std::size_t slot = range.begin(); slot < range.end(); ++slot) {
            const std::uint32_t input = slot_to_input[slot];
            const Photon& ph = photons[input];
            // One dither for all three channels: each is still unbiased, and
            // a grey photon stays grey.
            Rng rng(seed, domain, input);
            const glm::vec3 dither(rng.uniform());
            m_photons[slot] = {m_power.encode(ph.power, dither),
                               encode_octahedral(ph.direction), encode_octahedral(ph.normal)};
        }
    });
}

std::size_t PhotonStore::bytes() const {
    return sizeof(*this) - sizeof(KdTree) + m_tree.bytes() + m_photons.capacity() * sizeof(PackedPhoton);
}

} // namespace pm::detail
