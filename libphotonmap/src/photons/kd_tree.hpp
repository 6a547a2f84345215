#pragma once
// The one file that knows FLANN: a static 3-d kd-tree over points, answering
// bounded k-nearest queries (the k nearest within a maximum radius).
#include <glm/vec3.hpp>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace pm::detail {

struct Neighbor {
    std::uint32_t index;  // into the points the tree was built from
    float distance2;      // squared distance to the query
};

class KdTree {
public:
    // Copies the points (FLANN reorders them into tree order).
    explicit KdTree(const std::vector<glm::vec3>& points);
    ~KdTree();
    KdTree(KdTree&&) noexcept;
    KdTree& operator=(KdTree&&) noexcept;

    // Up to k nearest points with squared distance < max_distance2, written
    // to `out` (cleared first); nearest first when `sorted`. Thread-safe.
    void knn(const glm::vec3& query, std::size_t k, float max_distance2, std::vector<Neighbor>& out,
             bool sorted = true) const;

    std::size_t size() const { return m_size; }
    std::size_t bytes() const;

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
    std::size_t m_size = 0;
};

} // namespace pm::detail
