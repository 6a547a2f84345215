#include "record_cache.hpp"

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
}

RecordCache::RecordCache(const PhotonStore& store, const RecordLookup& lookup)
    : m_lookup(lookup), m_size(store.size()), m_slots(std::make_unique<std::atomic<std::uint64_t>[]>(store.size())),
      m_store(&store) {}

std::size_t RecordCache::bytes() const {
    std::size_t b = sizeof(*this) + m_size * sizeof(std::atomic<std::uint64_t>) +
                    (m_normals.capacity() + m_ids.capacity()) * sizeof(std::uint32_t);
    if (m_own_tree) b += m_own_tree->bytes();
    return b;
}

std::size_t RecordCache::filled() const {
    std::size_t n = 0;
    for (std::size_t i = 0; i < size(); ++i) n += (m_slots[i].load(std::memory_order_relaxed) & kReady) != 0;
    return n;
}

} // namespace pm::detail
