#pragma once
// A photon map's storage: the kd-tree (which holds the positions, in its slot
// order) and each photon's packed power, direction and normal in the same
// order. 12 bytes of payload a photon beside FLANN's 16 (coordinates and
// index) and its nodes; a 48-byte Photon was kept beside a second copy of the
// positions before.
//
// Power is rounded stochastically (shared_exponent.hpp) with a dither drawn
// from Rng(seed, domain, input index): unbiased, and the same for the same
// photons whatever the thread count.
#include "kd_tree.hpp"
#include "octahedral.hpp"
#include "photon.hpp"
#include "shared_exponent.hpp"
#include "../sampling/rng.hpp"

#include <cstddef>
#include <cstdint>
#include <iterator>
#include <vector>

namespace pm::detail {

class PhotonStore {
public:
    PhotonStore(); // empty
    // slot_of_input, when given, receives the slot of each input photon: what
    // picks photons by their place in the tracer's order, which unlike the
    // slot order does not move when float rounding reshapes the tree (the
    // same scene at another scale, tests/stress/test_scale.cpp).
    PhotonStore(const std::vector<Photon>& photons, std::uint64_t seed, RngDomain domain,
                std::vector<std::uint32_t>* slot_of_input = nullptr, int leaf_size = KdTree::kLeafSize);

    std::size_t size() const { return m_photons.size(); }
    bool empty() const { return m_photons.empty(); }
    // Neighbour indices are slots of this store.
    const KdTree& tree() const { return m_tree; }

    glm::vec3 position(std::uint32_t slot) const { return m_tree.position(slot); }
    glm::vec3 power(std::uint32_t slot) const { return m_power.decode(m_photons[slot].power); }
    glm::vec3 direction(std::uint32_t slot) const { return decode_octahedral(m_photons[slot].direction); }
    glm::vec3 normal(std::uint32_t slot) const { return decode_octahedral(m_photons[slot].normal); }
    // Whether the photon arrived from the side `n` faces (decoded without a square root).
    bool arrived_against(std::uint32_t slot, const glm::vec3& n) const {
        return glm::dot(decode_octahedral_unnormalised(m_photons[slot].direction), n) < 0.0f;
    }
    // Whether the photon's normal is within acos(min_cos) of unit `n`, min_cos >= 0.
    bool normal_within(std::uint32_t slot, const glm::vec3& n, float min_cos) const {
        const glm::vec3 m = decode_octahedral_unnormalised(m_photons[slot].normal);
        const float c = glm::dot(m, n);
        return c >= 0.0f && c * c >= min_cos * min_cos * glm::dot(m, m);
    }
    Photon operator[](std::size_t slot) const {
        const auto s = std::uint32_t(slot);
        return {position(s), power(s), direction(s), normal(s)};
    }

    // Decoded photons in slot order (tests, statistics).
    class Iterator {
    public:
        using iterator_category = std::input_iterator_tag;
        using value_type = Photon;
        using difference_type = std::ptrdiff_t;
        using pointer = void;
        using reference = Photon;
        Iterator(const PhotonStore* store, std::size_t slot) : m_store(store), m_slot(slot) {}
        Photon operator*() const { return (*m_store)[m_slot]; }
        Iterator& operator++() { ++m_slot; return *this; }
        bool operator==(const Iterator& o) const { return m_slot == o.m_slot; }
        bool operator!=(const Iterator& o) const { return m_slot != o.m_slot; }

    private:
        const PhotonStore* m_store;
        std::size_t m_slot;
    };
    Iterator begin() const { return {this, 0}; }
    Iterator end() const { return {this, size()}; }

    std::size_t bytes() const;

private:
    KdTree m_tree;
    std::vector<PackedPhoton> m_photons;
    RelativeRgb32 m_power; // relative to the brightest photon's largest channel
};

} // namespace pm::detail
