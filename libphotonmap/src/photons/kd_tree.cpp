#include "kd_tree.hpp"

#include <flann/algorithms/dist.h>
#include <flann/algorithms/kdtree_single_index.h>
#include <flann/util/matrix.h>
#include <flann/util/result_set.h>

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

void KdTree::knn(const glm::vec3& query, std::size_t k, float max_distance2, std::vector<Neighbor>& out) const {
    out.clear();
    if (!m_impl->tree || k == 0 || !(max_distance2 > 0.0f)) return;
    thread_local std::vector<std::size_t> indices;
    thread_local std::vector<float> dists;
    flann::KNNRadiusResultSet<float> result(max_distance2, k);
    const float q[3] = {query.x, query.y, query.z};
    m_impl->tree->findNeighbors(result, q, flann::SearchParams(flann::FLANN_CHECKS_UNLIMITED, 0.0f, true));
    const std::size_t n = result.size();
    indices.resize(n);
    dists.resize(n);
    result.copy(indices.data(), dists.data(), n, true);
    out.reserve(n);
    for (std::size_t i = 0; i < n; ++i) out.push_back({std::uint32_t(indices[i]), dists[i]});
}

std::size_t KdTree::bytes() const {
    return m_impl->tree ? std::size_t(m_impl->tree->usedMemory()) + m_size * 3 * sizeof(float) : 0;
}

} // namespace pm::detail
