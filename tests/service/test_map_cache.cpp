// MapCache with a fake build function: one build per id under races, LRU
// eviction by bytes, shared ownership across eviction, cancellation.
#include "map_cache.hpp"

#include <photonmap/error.hpp>

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

namespace {

using namespace std::chrono_literals;

struct FakeBuilds {
    std::atomic<int> started{0};
    std::size_t bytes = 100;
    std::chrono::milliseconds duration{50};

    pmd::BuildFunction function() {
        return [this](const std::string&, std::shared_ptr<const pm::Scene>, pmd::BuildContext& ctx) {
            ++started;
            const auto end = std::chrono::steady_clock::now() + duration;
            while (std::chrono::steady_clock::now() < end) {
                if (ctx.cancel_token().is_cancelled()) throw pm::Cancelled();
                ctx.report("global photons", 0.5);
                std::this_thread::sleep_for(1ms);
            }
            auto a = std::make_shared<pmd::SceneAssets>();
            a->record.scene_bytes = bytes;
            return std::shared_ptr<const pmd::SceneAssets>(a);
        };
    }
};

TEST(MapCache, ExactlyOneBuildWhenManyRequestsRace) {
    pmd::Metrics metrics;
    FakeBuilds builds;
    pmd::MapCache cache({1 << 20, 2}, builds.function(), metrics);
    std::vector<std::thread> threads;
    std::atomic<int> ok{0};
    for (int i = 0; i < 16; ++i)
        threads.emplace_back([&] {
            const auto a = cache.acquire("aaaaaaaaaaaaaaaa", 10s);
            if (a.assets) ++ok;
        });
    for (auto& t : threads) t.join();
    EXPECT_EQ(ok, 16);
    EXPECT_EQ(builds.started, 1);
    EXPECT_EQ(metrics.builds_started.value(), 1u);
    EXPECT_EQ(metrics.cache_misses.value() + metrics.cache_hits.value(), 16u);
    EXPECT_TRUE(cache.acquire("aaaaaaaaaaaaaaaa", 0s).hit);
}

TEST(MapCache, EvictsTheLeastRecentlyUsedAndInFlightHoldersKeepTheirAssets) {
    pmd::Metrics metrics;
    FakeBuilds builds;
    pmd::MapCache cache({250, 1}, builds.function(), metrics); // room for two scenes of 100
    const auto a = cache.acquire("a", 10s).assets;
    cache.acquire("b", 10s);
    cache.acquire("a", 10s); // a is now more recent than b
    cache.acquire("c", 10s); // over budget: b goes
    EXPECT_EQ(metrics.cache_evictions.value(), 1u);
    EXPECT_TRUE(cache.info("a"));
    EXPECT_FALSE(cache.info("b"));
    EXPECT_TRUE(cache.info("c"));
    EXPECT_EQ(cache.bytes(), 200u);
    cache.acquire("d", 10s); // a goes, but our hold on it stays valid
    EXPECT_FALSE(cache.info("a"));
    EXPECT_EQ(a->record.scene_bytes, 100u);
    EXPECT_TRUE(cache.record("a")); // its build record is kept
    EXPECT_EQ(builds.started, 4);
    EXPECT_FALSE(cache.acquire("a", 10s).hit); // rebuilt on use
    EXPECT_EQ(builds.started, 5);
}

TEST(MapCache, ASceneLargerThanTheBudgetStaysUntilTheNext) {
    pmd::Metrics metrics;
    FakeBuilds builds;
    builds.bytes = 1000;
    pmd::MapCache cache({500, 1}, builds.function(), metrics);
    cache.acquire("a", 10s);
    EXPECT_TRUE(cache.info("a"));
    cache.acquire("b", 10s);
    EXPECT_FALSE(cache.info("a"));
    EXPECT_TRUE(cache.info("b"));
}

TEST(MapCache, WaitRunsOutWithNotReadyAndEraseCancels) {
    pmd::Metrics metrics;
    FakeBuilds builds;
    builds.duration = 10s;
    pmd::MapCache cache({1 << 20, 1}, builds.function(), metrics);
    EXPECT_THROW(cache.acquire("slow", 50ms), pmd::NotReady);
    const auto info = cache.info("slow");
    ASSERT_TRUE(info);
    EXPECT_NE(info->status, pmd::BuildStatus::ready);
    const auto t0 = std::chrono::steady_clock::now();
    cache.erase("slow");
    cache.shutdown();
    EXPECT_LT(std::chrono::steady_clock::now() - t0, 5s);
    EXPECT_EQ(metrics.builds_cancelled.value(), 1u);
}

TEST(MapCache, FailedBuildReportsItsErrorAndIsRetriedOnEnsure) {
    pmd::Metrics metrics;
    std::atomic<int> calls{0};
    pmd::MapCache cache(
        {1 << 20, 1},
        [&](const std::string&, std::shared_ptr<const pm::Scene>, pmd::BuildContext&) -> pmd::AssetsPtr {
            if (++calls == 1) throw pm::SceneError("accessor 3 out of range");
            auto a = std::make_shared<pmd::SceneAssets>();
            return a;
        },
        metrics);
    try {
        cache.acquire("x", 10s);
        FAIL();
    } catch (const pmd::BuildFailed& e) {
        EXPECT_EQ(e.code, pmd::BuildError::invalid_scene);
    }
    EXPECT_EQ(cache.info("x")->status, pmd::BuildStatus::failed);
    cache.ensure("x");
    EXPECT_NO_THROW(cache.acquire("x", 10s));
    EXPECT_EQ(calls, 2);
}

} // namespace
