#include "kd_tree.hpp"

#include <flann/algorithms/dist.h>
#include <flann/algorithms/kdtree_single_index.h>
#include <flann/util/matrix.h>
#include <flann/util/result_set.h>

#include <algorithm>

namespace pm::detail {

using FlannTree = flann::KDTreeSingleIndex<flann::L2_Simple<float>>;

struct KdTree::Impl {
    std::vector<float> coords; // only needed while building: reorder=true copies the points
    std::unique_ptr<FlannTree> tree;
};

KdTree::KdTree(const std::vector<glm::vec3>& points) : m_impl(std::make_unique<Impl>()), m_size(points.size()) {
    if (points.empty()) return;
    m_impl->coords.resize(points.size() * 3);
    for (std::size_t i = 0; i < points.size(); ++i) {
        m_impl->coords[3 * i] = points[i].x;
        m_impl->coords[3 * i + 1] = points[i].y;
        m_impl->coords[3 * i + 2] = points[i].z;
    }
    const flann::Matrix<float> data(m_impl->coords.data(), points.size(), 3);
    // Leaf size 10 measured fastest for k = 50 queries here; reorder=true
    // keeps a tree-ordered copy of the points (4x faster searches).
    m_impl->tree = std::make_unique<FlannTree>(data, flann::KDTreeSingleIndexParams(10, true));
    m_impl->tree->buildIndex();
    m_impl->coords.clear();
    m_impl->coords.shrink_to_fit();
}

KdTree::~KdTree() = default;
KdTree::KdTree(KdTree&&) noexcept = default;
KdTree& KdTree::operator=(KdTree&&) noexcept = default;

namespace {

// Bounded k-nearest result set writing straight into the caller's reused
// vector: a max-heap on distance, so no allocation and no copy per query.
class BoundedKnn final : public flann::ResultSet<float> {
public:
    BoundedKnn(std::vector<Neighbor>& out, std::size_t k, float max_distance2)
        : m_out(out), m_k(k), m_worst(max_distance2) {}
    bool full() const override { return m_out.size() == m_k; }
    float worstDist() const override { return m_worst; }
    void addPoint(float dist, std::size_t index) override {
        if (dist >= m_worst) return;
        if (m_out.size() < m_k) {
            // Fill unordered; heapify once when full.
            m_out.push_back({std::uint32_t(index), dist});
            if (m_out.size() == m_k) {
                std::make_heap(m_out.begin(), m_out.end(), farther);
                m_worst = m_out.front().distance2;
            }
            return;
        }
        std::pop_heap(m_out.begin(), m_out.end(), farther);
        m_out.back() = {std::uint32_t(index), dist};
        std::push_heap(m_out.begin(), m_out.end(), farther);
        m_worst = m_out.front().distance2;
    }

private:
    static bool farther(const Neighbor& a, const Neighbor& b) {
        return a.distance2 < b.distance2 || (a.distance2 == b.distance2 && a.index < b.index);
    }
    std::vector<Neighbor>& m_out;
    std::size_t m_k;
    float m_worst;
};

} // namespace

void KdTree::knn(const glm::vec3& query, std::size_t k, float max_distance2, std::vector<Neighbor>& out,
                 bool sorted) const {
    out.clear();
    if (!m_impl->tree || k == 0 || !(max_distance2 > 0.0f)) return;
    out.reserve(k);
    BoundedKnn result(out, k, max_distance2);
    const float q[3] = {query.x, query.y, query.z};
    m_impl->tree->findNeighbors(result, q, flann::SearchParams(flann::FLANN_CHECKS_UNLIMITED, 0.0f, false));
    // Nearest first, ties by index: deterministic whatever the traversal order.
    if (sorted)
        std::sort(out.begin(), out.end(), [](const Neighbor& a, const Neighbor& b) {
        return a.distance2 < b.distance2 || (a.distance2 == b.distance2 && a.index < b.index);
    });
}

std::size_t KdTree::bytes() const {
    return m_impl->tree ? std::size_t(m_impl->tree->usedMemory()) + m_size * 3 * sizeof(float) : 0;
}

} // namespace pm::detail
