#include "record_cache.hpp"

#include <oneapi/tbb/parallel_for.h>

namespace pm::detail {

namespace {

std::vector<glm::vec3> positions_of(const std::vector<RecordSite>& sites) {
    std::vector<glm::vec3> p(sites.size());
    for (std::size_t i = 0; i < sites.size(); ++i) p[i] = sites[i].position;
    return p;
}

} // namespace

RecordCache::RecordCache(const std::vector<RecordSite>& sites, const RecordLookup& lookup, int leaf_size)
    : m_lookup(lookup), m_size(sites.size()), m_slots(std::make_unique<std::atomic<std::uint64_t>[]>(sites.size())) {
    std::vector<std::uint32_t> slot_to_input;
    m_own_tree.emplace(positions_of(sites), &slot_to_input, leaf_size);
    m_normals.resize(sites.size());
    for (std::size_t slot = 0; slot < sites.size(); ++slot)
        m_normals[slot] = encode_octahedral(sites[slot_to_input[slot]].normal);
    m_ids = std::move(slot_to_input);
    if (lookup.directional) m_dirs = std::make_unique<std::atomic<std::uint32_t>[]>(m_size);
    if (lookup.area_weights && m_size > 0 && lookup.max_radius > 0.0f) {
        // Each record's k-th nearest fellow (its own tree's k + 1 nearest include itself).
        const std::size_t k = std::min(lookup.k, kMaxK);
        // Sparse records are found farther than the lookup's radius: an area cut
        // there would weigh them below the dense ones, which the weights are for.
        const float max_r2 = lookup.max_radius * lookup.max_radius, search_r2 = 64.0f * max_r2;
        m_area.resize(m_size);
        oneapi::tbb::parallel_for(oneapi::tbb::blocked_range<std::size_t>(0, m_size, 1024), [&](auto range) {
            std::vector<Neighbor> found;
            for (std::size_t slot = range.begin(); slot < range.end(); ++slot) {
                m_own_tree->knn(m_own_tree->position(std::uint32_t(slot)), k + 1, search_r2, found, false);
                float r2 = search_r2;
                if (found.size() == k + 1) {
                    r2 = 0.0f;
                    for (const Neighbor& nb : found) r2 = std::max(r2, nb.distance2);
                }
                // pi r^2 / k; the factor common to all records is dropped. Normalised
                // to the radius, so a blend's weights stay well inside float range.
                m_area[slot] = std::max(r2 / max_r2, 1e-8f);
            }
        });
    }
}

std::size_t RecordCache::bytes() const {
    std::size_t b = sizeof(*this) + m_size * sizeof(std::atomic<std::uint64_t>) +
                    (m_normals.capacity() + m_ids.capacity()) * sizeof(std::uint32_t) + m_area.capacity() * sizeof(float) +
                    (m_dirs ? m_size * sizeof(std::atomic<std::uint32_t>) : 0);
    if (m_own_tree) b += m_own_tree->bytes();
    return b;
}

std::size_t RecordCache::filled() const {
    std::size_t n = 0;
    for (std::size_t i = 0; i < size(); ++i) n += (m_slots[i].load(std::memory_order_relaxed) & kReady) != 0;
    return n;
}

} // namespace pm::detail
