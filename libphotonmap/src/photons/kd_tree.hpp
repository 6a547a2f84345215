#pragma once
// The one file that knows FLANN: a static 3-d kd-tree over points, answering
// bounded k-nearest queries (the k nearest within a maximum radius).
//
// The tree numbers its points by *slot*: their place in FLANN's own
// tree-ordered copy of the coordinates. That copy is the only copy of the
// positions (position(slot) reads it), so what a tree indexes needs no
// position of its own, and payload stored in slot order is read in the
// order a query visits it.
#include <glm/vec3.hpp>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace pm::detail {

struct Neighbor {
    std::uint32_t index;  // the point's slot in the tree
    float distance2;      // squared distance to the query
};

class KdTree {
public:
    // Points per leaf. Larger leaves mean fewer 40-byte FLANN nodes (about
    // 2.2 bytes a point at 64 against 14 at 10) and, on the photon maps here,
    // faster k = 1 ... 64 queries as well: a leaf's points are scanned in
    // memory order (bench/perf_bench's flann_k*_ratio and README).
    static constexpr int kLeafSize = 64;

    // Copies the points into FLANN's tree order. slot_to_input, when given,
    // receives for each slot the index of its point in `points`.
    explicit KdTree(const std::vector<glm::vec3>& points, std::vector<std::uint32_t>* slot_to_input = nullptr,
                    int leaf_size = kLeafSize);
    ~KdTree();
    KdTree(KdTree&&) noexcept;
    KdTree& operator=(KdTree&&) noexcept;

    // Up to k nearest points with squared distance < max_distance2, written
    // to `out` (cleared first); nearest first when `sorted`. Thread-safe.
    void knn(const glm::vec3& query, std::size_t k, float max_distance2, std::vector<Neighbor>& out,
             bool sorted = true) const;

    glm::vec3 position(std::uint32_t slot) const {
        const float* p = m_rows + 3 * std::size_t(slot);
        return {p[0], p[1], p[2]};
    }
    std::size_t size() const { return m_size; }
    // FLANN's nodes, its index array and its copy of the coordinates.
    std::size_t bytes() const;

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
    const float* m_rows = nullptr; // FLANN's tree-ordered coordinates, 3 per slot
    std::size_t m_size = 0;
};

} // namespace pm::detail
