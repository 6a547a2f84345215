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
// bytes are known up front (PhotonMaps::bytes, the service's LRU budget):
// 8 bytes a record (the value rounded to nearest in 62 bits, 2^-17 of its
// largest channel at worst, and a ready bit in one atomic word), plus a
// kd-tree, a packed normal, the record's id and, with area weights, its area.
#include "kd_tree.hpp"
#include "octahedral.hpp"
#include "shared_exponent.hpp"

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
#include <type_traits>
#include <vector>

namespace pm::detail {

struct RecordSite {
    glm::vec3 position;
    glm::vec3 normal; // unit, facing the side the record shades
};

// What a directional record's fill returns: its irradiance about its normal
// and the direction of its vector irradiance D = int L w dw (unit), so that
// a shading normal tilted from the record's is served to first order:
// E(n_s) = E (n_s . d) / (n . d), exact while no light arrives from below
// n_s's horizon (RecordLookup::directional).
struct RecordValue {
    glm::vec3 value{0.0f};
    glm::vec3 direction{0.0f};
};

struct RecordLookup {
    std::size_t k = 8;            // records blended per lookup
    float max_radius = 0.0f;      // world units; records farther away are ignored
    float min_cos = 0.8f;         // weight reaches 0 at this normal cosine ...
    float full_cos = 0.95f;       // ... and 1 at this one
    // Weigh each record also by the area it stands for, pi r^2 / k with r the
    // distance of its k-th nearest fellow record: for records whose density
    // follows the value (at photons of a caustic), so that a blend near a
    // bright caustic's edge is not drawn to the many records on its bright
    // side. The blend is then a kernel average over area, not over records.
    bool area_weights = false;
    // With area_weights: blend only where the records lie about as densely
    // around p as around themselves, the (k+1)-th record's distance^2 at p (or
    // max_radius^2 when fewer lie within it) at most max_spread x the blended
    // records' mean area; else nullopt. Beyond a caustic's edge the nearest
    // records all lie inside it, and a blend of them would carry its light
    // outwards.
    float max_spread = 0.0f;
    // Records carry their vector irradiance's direction (RecordValue), and a
    // lookup given a shading normal turns each record to it.
    bool directional = false;
};

class RecordCache {
public:
    static constexpr std::size_t kMaxK = 31;
    // Records at `sites`; builds a kd-tree over their positions. Records are
    // numbered in the tree's slot order, not in the order of `sites`; id()
    // gives back a record's place in `sites`.
    RecordCache(const std::vector<RecordSite>& sites, const RecordLookup& lookup, int leaf_size = KdTree::kLeafSize);
    RecordCache(const RecordCache&) = delete;
    RecordCache& operator=(const RecordCache&) = delete;

    std::size_t size() const { return m_size; }
    // Where record `index` sits: what its fill evaluates.
    RecordSite site(std::uint32_t index) const { return {tree().position(index), normal(index)}; }
    // What a fill seeds its random stream from: the record's place in the
    // sites it was made from (stable when float rounding reshapes the tree,
    // unlike its index).
    std::uint32_t id(std::uint32_t index) const { return m_ids[index]; }
    const RecordLookup& parameters() const { return m_lookup; }
    // Bytes held: the value words, the tree, normals, ids and areas.
    std::size_t bytes() const;
    // Records filled so far (for stats and tests).
    std::size_t filled() const;

    // Blended value at p for a surface facing n, filling missing records with
    // fill(index) -> glm::vec3 (which must depend only on the index and the
    // maps). nullopt when no record lies near enough facing the same way.
    // `blend_radius`, when given, receives the radius the blend's weights fall to 0 at;
    // `none_near`, whether nullopt meant that no record lies within max_radius.
    // `shading`, for directional records: the shading normal each record is
    // turned to (the normal of the surface being shaded, if not given). Fill
    // returns RecordValue for directional records.
    template <class Fill>
    std::optional<glm::vec3> lookup(const glm::vec3& p, const glm::vec3& n, Fill&& fill,
                                    float* blend_radius = nullptr, bool* none_near = nullptr,
                                    const glm::vec3* shading = nullptr) const;

    // The value of one record, filled with fill(index) when missing; with
    // `direction`, a directional record's direction too.
    template <class Fill>
    glm::vec3 value(std::uint32_t index, Fill&& fill, glm::vec3* direction = nullptr) const;

    // Directional records: each one's vector irradiance is rebuilt from its
    // value's luminance Y and direction d as Y (n + d_t / (n . d)), d_t the
    // part of d along the surface, with n . d held to at least kMinDirCos
    // (light all but along the horizon says little of how it falls on a
    // tilted normal); the blend averages them with the values'
    // weights and turns the blended value by max(0, ns . D) / Y (at most
    // kMaxTurn). Blending first keeps one record's noisy direction from
    // reaching the clamps on its own.
    static constexpr float kMinDirCos = 0.05f;
    static constexpr float kMaxTurn = 4.0f;

private:
    using Code = PackedRgb62;
    static constexpr std::uint64_t kReady = std::uint64_t(1) << 63; // above Code's 62 bits
    static constexpr int kBase = -126; // Code::base_for(FLT_MAX): the whole float range

    const KdTree& tree() const { return *m_own_tree; }
    glm::vec3 normal(std::uint32_t index) const { return decode_octahedral(m_normals[index]); }

    RecordLookup m_lookup;
    std::size_t m_size = 0;
    std::unique_ptr<std::atomic<std::uint64_t>[]> m_slots; // 0: not filled yet
    std::optional<KdTree> m_own_tree;
    std::vector<std::uint32_t> m_normals; // octahedral, in slot order
    std::vector<std::uint32_t> m_ids;     // place in the sites, in slot order
    std::vector<float> m_area;            // RecordLookup::area_weights, in slot order
    // RecordLookup::directional: each record's direction (octahedral), written
    // before its value word is published.
    std::unique_ptr<std::atomic<std::uint32_t>[]> m_dirs;
};

template <class Fill>
glm::vec3 RecordCache::value(std::uint32_t index, Fill&& fill, glm::vec3* direction) const {
    std::atomic<std::uint64_t>& slot = m_slots[index];
    const std::uint64_t stored = slot.load(std::memory_order_acquire);
    if (stored & kReady) {
        if (direction) *direction = m_dirs ? decode_octahedral(m_dirs[index].load(std::memory_order_relaxed)) : glm::vec3(0.0f);
        return Code::decode(stored, kBase);
    }
    // Another thread may be filling the same record: both compute the same
    // value (it depends on the index only), the first one stores it. The
    // filler returns the rounded value too, so a frame that fills a record
    // sees exactly what later frames read.
    glm::vec3 v;
    if constexpr (std::is_same_v<std::decay_t<decltype(fill(index))>, RecordValue>) {
        const RecordValue r = fill(index);
        v = r.value;
        // The same bits from every filler, so a race stores the same word.
        if (m_dirs) m_dirs[index].store(encode_octahedral(r.direction), std::memory_order_relaxed);
    } else {
        v = fill(index);
    }
    std::uint64_t word = Code::encode(v, kBase, glm::vec3(0.5f)) | kReady;
    std::uint64_t expected = 0;
    if (!slot.compare_exchange_strong(expected, word, std::memory_order_acq_rel)) word = expected;
    if (direction) *direction = m_dirs ? decode_octahedral(m_dirs[index].load(std::memory_order_relaxed)) : glm::vec3(0.0f);
    return Code::decode(word, kBase);
}

template <class Fill>
std::optional<glm::vec3> RecordCache::lookup(const glm::vec3& p, const glm::vec3& n, Fill&& fill,
                                             float* blend_radius, bool* none_near, const glm::vec3* shading) const {
    thread_local std::vector<Neighbor> found;
    const float max_r2 = m_lookup.max_radius * m_lookup.max_radius;
    const std::size_t k = std::min(m_lookup.k, kMaxK);
    tree().knn(p, k + 1, max_r2, found, false);
    if (none_near) *none_near = found.empty();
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
    glm::vec3 sum(0.0f), vector(0.0f);
    float wsum = 0.0f, plain = 0.0f; // plain: without the area weights, for the cut-off
    float luminance = 0.0f;          // directional records: the blend's Y, beside its vector irradiance
    // A fill may run another lookup on this thread: work on a copy.
    std::array<Neighbor, kMaxK + 1> near;
    const std::size_t count = std::min(found.size(), near.size());
    std::copy_n(found.begin(), count, near.begin());
    for (std::size_t i = 0; i < count; ++i) {
        const Neighbor& nb = near[i];
        const float wd = 1.0f - std::sqrt(nb.distance2) * inv_r;
        if (!(wd > 0.0f)) continue;
        const float wn = std::clamp((glm::dot(normal(nb.index), n) - m_lookup.min_cos) * inv_cos, 0.0f, 1.0f);
        if (!(wd * wn > 0.0f)) continue;
        const float w = wd * wn * (m_area.empty() ? 1.0f : m_area[nb.index]);
        if (m_dirs) {
            glm::vec3 d;
            const glm::vec3 v = value(nb.index, fill, &d);
            const float y = (v.x + v.y + v.z) / 3.0f;
            sum += w * v;
            luminance += w * y;
            // Y (n + d_t / (n . d)): its component along the record's normal is Y exactly.
            const glm::vec3 rn = normal(nb.index);
            const float nd = glm::dot(rn, d);
            vector += (w * y) * (rn + (d - nd * rn) / std::max(nd, kMinDirCos));
        } else {
            sum += w * value(nb.index, fill);
        }
        wsum += w;
        plain += wd * wn;
    }
    if (!(plain > 1e-6f) || !(wsum > 0.0f)) return std::nullopt;
    if (m_lookup.max_spread > 0.0f && !m_area.empty() && r2 > m_lookup.max_spread * max_r2 * (wsum / plain))
        return std::nullopt;
    if (m_dirs && luminance > 0.0f)
        return sum / wsum * std::clamp(glm::dot(shading ? *shading : n, vector) / luminance, 0.0f, kMaxTurn);
    return sum / wsum;
}

} // namespace pm::detail
