#include "record_cache.hpp"

namespace pm::detail {

namespace {

std::vector<glm::vec3> positions_of(const std::vector<RecordSite>& sites) {
    std::vector<glm::vec3> p(sites.size());
    for (std::size_t i = 0; i < sites.size(); ++i) p[i] = sites[i].position;
    return p;
}

std::vector<glm::vec3> normals_of(const std::vector<RecordSite>& sites) {
    std::vector<glm::vec3> n(sites.size());
    for (std::size_t i = 0; i < sites.size(); ++i) n[i] = sites[i].normal;
    return n;
}

} // namespace

RecordCache::RecordCache(const std::vector<RecordSite>& sites, const RecordLookup& lookup)
    : m_lookup(lookup), m_normals(normals_of(sites)), m_slots(std::make_unique<Slot[]>(sites.size())) {
    m_own_tree.emplace(positions_of(sites));
}

RecordCache::RecordCache(const std::vector<RecordSite>& sites, const KdTree& tree, const RecordLookup& lookup)
    : m_lookup(lookup), m_normals(normals_of(sites)), m_slots(std::make_unique<Slot[]>(sites.size())),
      m_tree(&tree) {}

std::size_t RecordCache::bytes() const {
    std::size_t b = sizeof(*this) + m_normals.capacity() * sizeof(glm::vec3) + size() * sizeof(Slot);
    if (m_own_tree) b += m_own_tree->bytes();
    return b;
}

std::size_t RecordCache::filled() const {
    std::size_t n = 0;
    for (std::size_t i = 0; i < size(); ++i) n += m_slots[i].state.load(std::memory_order_relaxed) == 2;
    return n;
}

} // namespace pm::detail
