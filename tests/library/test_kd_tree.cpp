// The FLANN kd-tree's bounded k-nearest queries against a brute-force search.
#include "photons/kd_tree.hpp"
#include "sampling/rng.hpp"

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <algorithm>
#include <thread>

using namespace pm::detail;

namespace {

std::vector<Neighbor> brute_force(const std::vector<glm::vec3>& pts, const glm::vec3& q, std::size_t k, float r2) {
    std::vector<Neighbor> all;
    for (std::size_t i = 0; i < pts.size(); ++i) {
        const glm::vec3 d = pts[i] - q;
        const float d2 = glm::dot(d, d);
        if (d2 < r2) all.push_back({std::uint32_t(i), d2});
    }
    std::sort(all.begin(), all.end(), [](const Neighbor& a, const Neighbor& b) {
        return a.distance2 < b.distance2 || (a.distance2 == b.distance2 && a.index < b.index);
    });
    if (all.size() > k) all.resize(k);
    return all;
}

void compare(const std::vector<glm::vec3>& pts, Rng& rng, const char* what, int leaf = KdTree::kLeafSize) {
    std::vector<std::uint32_t> input;
    const KdTree tree(pts, &input, leaf);
    ASSERT_EQ(tree.size(), pts.size());
    // Slots are a permutation of the input, and each slot's position is its point's.
    ASSERT_EQ(input.size(), pts.size());
    std::vector<bool> seen(pts.size(), false);
    for (std::uint32_t s = 0; s < input.size(); ++s) {
        ASSERT_LT(input[s], pts.size());
        ASSERT_FALSE(seen[input[s]]);
        seen[input[s]] = true;
        ASSERT_EQ(tree.position(s), pts[input[s]]) << what;
    }
    std::vector<Neighbor> got;
    for (int q = 0; q < 300; ++q) {
        const glm::vec3 query(rng.uniform() * 1.2f - 0.1f, rng.uniform() * 1.2f - 0.1f, rng.uniform() * 0.2f - 0.1f);
        for (std::size_t k : {std::size_t(1), std::size_t(8), std::size_t(50)}) {
            for (float r : {0.02f, 0.1f, 10.0f}) {
                tree.knn(query, k, r * r, got);
                for (Neighbor& nb : got) {
                    // The reported distance is the one to the slot's position.
                    const glm::vec3 d = tree.position(nb.index) - query;
                    EXPECT_FLOAT_EQ(nb.distance2, glm::dot(d, d)) << what;
                    nb.index = input[nb.index];
                }
                const auto want = brute_force(pts, query, k, r * r);
                ASSERT_EQ(got.size(), want.size()) << what << " k=" << k << " r=" << r;
                for (std::size_t i = 0; i < got.size(); ++i) {
                    // Same distances in order; indices may differ only among exact ties.
                    EXPECT_FLOAT_EQ(got[i].distance2, want[i].distance2) << what;
                    if (i + 1 < got.size() && got[i].distance2 != got[i + 1].distance2 &&
                        (i == 0 || got[i].distance2 != got[i - 1].distance2))
                        EXPECT_EQ(got[i].index, want[i].index) << what;
                }
            }
        }
    }
}

} // namespace

TEST(KdTree, MatchesBruteForceOnRandomPoints) {
    Rng rng(1, RngDomain::tests, 1);
    std::vector<glm::vec3> pts(20'000);
    for (auto& p : pts) p = {rng.uniform(), rng.uniform(), rng.uniform() * 0.2f - 0.1f};
    compare(pts, rng, "random");
    compare(pts, rng, "random, leaf 1", 1);
    compare(pts, rng, "random, leaf 10", 10);
}

TEST(KdTree, ConcurrentQueriesAgreeWithSerialOnes) {
    // Each thread's queries read their own slots (the distance notes its row per thread).
    Rng rng(1, RngDomain::tests, 3);
    std::vector<glm::vec3> pts(20'000);
    for (auto& p : pts) p = {rng.uniform(), rng.uniform(), rng.uniform()};
    const KdTree tree(pts);
    std::vector<glm::vec3> queries(2'000);
    for (auto& q : queries) q = {rng.uniform(), rng.uniform(), rng.uniform()};
    const auto run = [&](std::size_t begin, std::size_t step, std::vector<std::vector<Neighbor>>& out) {
        std::vector<Neighbor> got;
        for (std::size_t i = begin; i < queries.size(); i += step) {
            tree.knn(queries[i], 16, 0.01f, got);
            out[i] = got;
        }
    };
    std::vector<std::vector<Neighbor>> serial(queries.size()), parallel(queries.size());
    run(0, 1, serial);
    {
        std::vector<std::thread> threads;
        for (std::size_t t = 0; t < 4; ++t) threads.emplace_back([&, t] { run(t, 4, parallel); });
        for (auto& th : threads) th.join();
    }
    for (std::size_t i = 0; i < queries.size(); ++i) {
        ASSERT_EQ(serial[i].size(), parallel[i].size());
        for (std::size_t j = 0; j < serial[i].size(); ++j) {
            EXPECT_EQ(serial[i][j].index, parallel[i][j].index);
            EXPECT_EQ(serial[i][j].distance2, parallel[i][j].distance2);
        }
    }
}

TEST(KdTree, MatchesBruteForceOnAPlaneWithDuplicates) {
    // Photons on a wall: one coordinate constant, and stacked duplicates.
    Rng rng(1, RngDomain::tests, 2);
    std::vector<glm::vec3> pts;
    for (int i = 0; i < 15'000; ++i) pts.push_back({rng.uniform(), rng.uniform(), 0.0f});
    for (int i = 0; i < 200; ++i) pts.push_back({0.5f, 0.5f, 0.0f});
    compare(pts, rng, "planar");
}

TEST(KdTree, EmptyTreeAndZeroRadiusFindNothing) {
    const KdTree empty(std::vector<glm::vec3>{});
    std::vector<Neighbor> got{{1, 1.0f}};
    empty.knn({0, 0, 0}, 10, 1.0f, got);
    EXPECT_TRUE(got.empty());
    const KdTree one(std::vector<glm::vec3>{{0, 0, 0}});
    one.knn({0, 0, 0}, 10, 0.0f, got);
    EXPECT_TRUE(got.empty());
    one.knn({0, 0, 0}, 10, 1.0f, got);
    ASSERT_EQ(got.size(), 1u);
    EXPECT_EQ(got[0].distance2, 0.0f);
}
