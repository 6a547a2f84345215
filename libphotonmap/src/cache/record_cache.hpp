#pragma once
// A world-space cache of irradiance at records placed at fixed, deterministic
// world positions (photon hit points), filled lazily and shared by every
// frame rendered from the same photon maps.
//
// Two rules make it safe to share between frames and requests:
//  - a record's value is a function of its index and the maps only (the fill
//    seeds its own random stream from the index), so whichever frame fills it
//    first, the value is the same bit for bit, and a pose renders the same
//    image in a fresh process as in a warm one;
//  - a lookup blends the k nearest records with weights that fall to zero at
//    the (k+1)-th record's distance and at a normal cut-off, so the result is
//    continuous in the query position: no seams where the neighbour set
//    changes, and no flicker between frames (the records do not move).
// The storage is allocated when the maps are built and never grows, so the
// bytes are known up front (PhotonMaps::bytes, the service's LRU budget).
#include "../photons/kd_tree.hpp"

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

namespace pm::detail {

struct RecordSite {
    glm::vec3 position;
    glm::vec3 normal; // unit, facing the side the record shades
};

struct RecordLookup {
    std::size_t k = 8;            // records blended per lookup
    float max_radius = 0.0f;      // world units; records farther away are ignored
    float min_cos = 0.8f;         // weight reaches 0 at this normal cosine ...
    float full_cos = 0.95f;       // ... and 1 at this one
};

class RecordCache {
public:
    static constexpr std::size_t kMaxK = 31;
    // Records at `sites`; builds a kd-tree over their positions.
    RecordCache(const std::vector<RecordSite>& sites, const RecordLookup& lookup);
    // Records at `sites` whose positions are already indexed by `tree` (same
    // order, e.g. the caustic photon map's tree): no second tree is built.
    RecordCache(const std::vector<RecordSite>& sites, const KdTree& tree, const RecordLookup& lookup);
    RecordCache(const RecordCache&) = delete;
    RecordCache& operator=(const RecordCache&) = delete;

    std::size_t size() const { return m_normals.size(); }
    const RecordLookup& parameters() const { return m_lookup; }
    // Bytes held: values, normals, fill flags and the tree when owned.
    std::size_t bytes() const;
    // Records filled so far (for stats and tests).
    std::size_t filled() const;

    // Blended value at p for a surface facing n, filling missing records with
    // fill(index) -> glm::vec3 (which must depend only on the index and the
    // maps). nullopt when no record lies near enough facing the same way.
    // `blend_radius`, when given, receives the radius the blend's weights fall to 0 at.
    template <class Fill>
    std::optional<glm::vec3> lookup(const glm::vec3& p, const glm::vec3& n, Fill&& fill,
                                    float* blend_radius = nullptr) const;

    // The value of one record, filled with fill(index) when missing.
    template <class Fill>
    glm::vec3 value(std::uint32_t index, Fill&& fill) const;

private:
    struct Slot {
        glm::vec3 value{0.0f};
        std::atomic<std::uint32_t> state{0}; // 0 empty, 1 being written, 2 ready
    };
    const KdTree& tree() const { return m_own_tree ? *m_own_tree : *m_tree; }

    RecordLookup m_lookup;
    std::vector<glm::vec3> m_normals;
    std::unique_ptr<Slot[]> m_slots;
    std::optional<KdTree> m_own_tree;
    const KdTree* m_tree = nullptr;
};

template <class Fill>
glm::vec3 RecordCache::value(std::uint32_t index, Fill&& fill) const {
    Slot& slot = m_slots[index];
    if (slot.state.load(std::memory_order_acquire) == 2) return slot.value;
    // Another thread may be filling the same record: both compute the same
    // value (it depends on the index only), the first one stores it.
    const glm::vec3 v = fill(index);
    std::uint32_t expected = 0;
    if (slot.state.compare_exchange_strong(expected, 1, std::memory_order_acq_rel)) {
        slot.value = v;
        slot.state.store(2, std::memory_order_release);
    }
    return v;
}

template <class Fill>
std::optional<glm::vec3> RecordCache::lookup(const glm::vec3& p, const glm::vec3& n, Fill&& fill,
                                             float* blend_radius) const {
    thread_local std::vector<Neighbor> found;
    const float max_r2 = m_lookup.max_radius * m_lookup.max_radius;
    const std::size_t k = std::min(m_lookup.k, kMaxK);
    tree().knn(p, k + 1, max_r2, found, false);
    if (found.empty()) return std::nullopt;
    // The (k+1)-th nearest sets the radius, so the record entering or leaving
    // the blend does so with weight 0.
    float r2 = max_r2;
    if (found.size() == k + 1) {
        r2 = 0.0f;
        for (const Neighbor& nb : found) r2 = std::max(r2, nb.distance2);
    }
    const float inv_r = 1.0f / std::sqrt(std::max(r2, 1e-30f));
    if (blend_radius) *blend_radius = std::sqrt(r2);
    const float inv_cos = 1.0f / (m_lookup.full_cos - m_lookup.min_cos);
    glm::vec3 sum(0.0f);
    float wsum = 0.0f;
    // A fill may run another lookup on this thread: work on a copy.
    std::array<Neighbor, kMaxK + 1> near;
    const std::size_t count = std::min(found.size(), near.size());
    std::copy_n(found.begin(), count, near.begin());
    for (std::size_t i = 0; i < count; ++i) {
        const Neighbor& nb = near[i];
        const float wd = 1.0f - std::sqrt(nb.distance2) * inv_r;
        if (!(wd > 0.0f)) continue;
        const float wn = std::clamp((glm::dot(m_normals[nb.index], n) - m_lookup.min_cos) * inv_cos, 0.0f, 1.0f);
        const float w = wd * wn;
        if (!(w > 0.0f)) continue;
        sum += w * value(nb.index, fill);
        wsum += w;
    }
    if (!(wsum > 1e-6f)) return std::nullopt;
    return sum / wsum;
}

} // namespace pm::detail
