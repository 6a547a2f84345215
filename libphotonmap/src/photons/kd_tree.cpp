#include "kd_tree.hpp"

#include <stdexcept>

#include <flann/algorithms/dist.h>
#include <flann/algorithms/kdtree_single_index.h>
#include <flann/util/matrix.h>
#include <flann/util/result_set.h>

#include <algorithm>
#include <limits>

namespace pm::detail {

namespace {

// The row of FLANN's coordinate copy that this thread's last distance was
// measured to. FLANN hands a result set only the point's input index; the
// row is its slot, which is what KdTree reports (see below).
// Initial-exec: one fs-relative store per distance instead of a
// __tls_get_addr call (2.7 % of a frame) from this shared library.
[[gnu::tls_model("initial-exec")]] thread_local const float* t_last_row = nullptr;

// FLANN's L2_Simple (same sum in the same order, so the same distances),
// noting the row it measured. In a leaf FLANN measures a point and, when it is
// near enough, at once passes it to the result set: the result set reads the
// note. Checked by tests/library/test_kd_tree.cpp (slots against positions).
struct RowNotingL2 {
    typedef bool is_kdtree_distance;
    typedef float ElementType;
    typedef float ResultType;

    template <typename Iterator1, typename Iterator2>
    ResultType operator()(Iterator1 a, Iterator2 b, std::size_t size, ResultType /*worst_dist*/ = -1) const {
        t_last_row = &b[0];
        ResultType result = ResultType();
        for (std::size_t i = 0; i < size; ++i) {
            const ResultType diff = a[i] - b[i];
            result += diff * diff;
        }
        return result;
    }

    template <typename U, typename V>
    ResultType accum_dist(const U& a, const V& b, int) const {
        return (a - b) * (a - b);
    }
};

class FlannTree : public flann::KDTreeSingleIndex<RowNotingL2> {
public:
    using KDTreeSingleIndex::KDTreeSingleIndex;
    // With reorder = true FLANN searches its own tree-ordered copy; the base
    // class's pointers into the caller's (freed) buffer, 8 bytes a point,
    // are never read again.
    void drop_input_pointers() {
        auto& p = this->flann::NNIndex<RowNotingL2>::points_;
        p.clear();
        p.shrink_to_fit();
    }
};

// Accepts every point: one pass over the whole tree at build time, to learn
// where each input point's row lies.
class EveryPoint final : public flann::ResultSet<float> {
public:
    explicit EveryPoint(std::vector<std::pair<const float*, std::uint32_t>>& rows) : m_rows(rows) {}
    bool full() const override { return false; }
    float worstDist() const override { return std::numeric_limits<float>::infinity(); }
    void addPoint(float, std::size_t index) override { m_rows.push_back({t_last_row, std::uint32_t(index)}); }

private:
    std::vector<std::pair<const float*, std::uint32_t>>& m_rows;
};

} // namespace

struct KdTree::Impl {
    std::unique_ptr<FlannTree> tree;
};

KdTree::KdTree(const std::vector<glm::vec3>& points, std::vector<std::uint32_t>* slot_to_input, int leaf_size)
    : m_impl(std::make_unique<Impl>()), m_size(points.size()) {
    if (slot_to_input) slot_to_input->clear();
    if (points.empty()) return;
    if (points.size() > std::size_t(std::numeric_limits<std::int32_t>::max()))
        throw std::logic_error("kd-tree: more points than FLANN's int indices hold");
    std::vector<float> coords(points.size() * 3);
    for (std::size_t i = 0; i < points.size(); ++i) {
        coords[3 * i] = points[i].x;
        coords[3 * i + 1] = points[i].y;
        coords[3 * i + 2] = points[i].z;
    }
    const flann::Matrix<float> data(coords.data(), points.size(), 3);
    // reorder=true: FLANN keeps a tree-ordered copy of the points (4x faster
    // searches than reading them through its pointer array).
    m_impl->tree = std::make_unique<FlannTree>(data, flann::KDTreeSingleIndexParams(std::max(leaf_size, 1), true));
    m_impl->tree->buildIndex();
    m_impl->tree->drop_input_pointers();

    // Where FLANN put each point: visit them all once.
    std::vector<std::pair<const float*, std::uint32_t>> rows;
    rows.reserve(points.size());
    EveryPoint every(rows);
    const float origin[3] = {points[0].x, points[0].y, points[0].z};
    m_impl->tree->findNeighbors(every, origin, flann::SearchParams(flann::FLANN_CHECKS_UNLIMITED, 0.0f, false));
    if (rows.size() != points.size()) throw std::logic_error("kd-tree: FLANN's full traversal missed points");
    m_rows = std::min_element(rows.begin(), rows.end())->first;
    std::vector<std::uint32_t> order(points.size(), std::numeric_limits<std::uint32_t>::max());
    for (const auto& [row, input] : rows) {
        const std::size_t offset = std::size_t(row - m_rows);
        if (offset % 3 != 0 || offset / 3 >= order.size() || order[offset / 3] != std::numeric_limits<std::uint32_t>::max())
            throw std::logic_error("kd-tree: FLANN's rows are not one per point");
        order[offset / 3] = input;
    }
    if (slot_to_input) *slot_to_input = std::move(order);
}

KdTree::~KdTree() = default;
KdTree::KdTree(KdTree&&) noexcept = default;
KdTree& KdTree::operator=(KdTree&&) noexcept = default;

namespace {

// Nearest first, ties by slot: a total order, so results never depend on
// the traversal order.
struct Nearer {
    bool operator()(const Neighbor& a, const Neighbor& b) const {
        return a.distance2 < b.distance2 || (a.distance2 == b.distance2 && a.index < b.index);
    }
};

// Up to this k the result set is kept sorted by insertion, above it as a
// max-heap: for the 1- and 9-nearest lookups of the irradiance points and the
// record caches a short shift beats two heap passes.
constexpr std::size_t kInsertionK = 16;

// Bounded k-nearest result set writing straight into the caller's reused
// vector: no allocation and no copy per query.
class BoundedKnn final : public flann::ResultSet<float> {
public:
    BoundedKnn(std::vector<Neighbor>& out, std::size_t k, float max_distance2, const float* rows)
        : m_out(out), m_k(k), m_worst(max_distance2), m_rows(rows) {}
    bool full() const override { return m_out.size() == m_k; }
    float worstDist() const override { return m_worst; }
    void addPoint(float dist, std::size_t) override {
        if (dist >= m_worst) return;
        const Neighbor nb{std::uint32_t((t_last_row - m_rows) / 3), dist};
        if (m_k <= kInsertionK) insert_sorted(nb);
        else insert_heap(nb);
    }
    bool sorted() const { return m_k <= kInsertionK; }

private:
    void insert_sorted(const Neighbor& nb) {
        if (m_out.size() < m_k) m_out.push_back(nb);
        else m_out.back() = nb; // the farthest leaves
        std::size_t i = m_out.size() - 1;
        for (; i > 0 && Nearer{}(nb, m_out[i - 1]); --i) m_out[i] = m_out[i - 1];
        m_out[i] = nb;
        if (m_out.size() == m_k) m_worst = m_out.back().distance2;
    }

    void insert_heap(const Neighbor& nb) {
        if (m_out.size() < m_k) {
            // Fill unordered; heapify once when full.
            m_out.push_back(nb);
            if (m_out.size() == m_k) {
                std::make_heap(m_out.begin(), m_out.end(), Nearer{});
                m_worst = m_out.front().distance2;
            }
            return;
        }
        // Replace the farthest (the top) and sift it down: one pass, not a pop and a push.
        const std::size_t n = m_out.size();
        std::size_t i = 0;
        for (;;) {
            std::size_t child = 2 * i + 1;
            if (child >= n) break;
            if (child + 1 < n && Nearer{}(m_out[child], m_out[child + 1])) ++child;
            if (!Nearer{}(nb, m_out[child])) break;
            m_out[i] = m_out[child];
            i = child;
        }
        m_out[i] = nb;
        m_worst = m_out.front().distance2;
    }

    std::vector<Neighbor>& m_out;
    std::size_t m_k;
    float m_worst;
    const float* m_rows;
};

} // namespace

void KdTree::knn(const glm::vec3& query, std::size_t k, float max_distance2, std::vector<Neighbor>& out,
                 bool sorted) const {
    out.clear();
    if (!m_impl->tree || k == 0 || !(max_distance2 > 0.0f)) return;
    out.reserve(k);
    BoundedKnn result(out, k, max_distance2, m_rows);
    const float q[3] = {query.x, query.y, query.z};
    m_impl->tree->findNeighbors(result, q, flann::SearchParams(flann::FLANN_CHECKS_UNLIMITED, 0.0f, false));
    if (sorted && !result.sorted()) std::sort(out.begin(), out.end(), Nearer{});
}

std::size_t KdTree::bytes() const {
    if (!m_impl->tree) return sizeof(*this) + sizeof(Impl);
    // usedMemory: FLANN's node pool and its int index per point; plus its
    // coordinate copy and the index object itself.
    return sizeof(*this) + sizeof(Impl) + sizeof(FlannTree) + std::size_t(m_impl->tree->usedMemory()) +
           m_size * 3 * sizeof(float);
}

} // namespace pm::detail
