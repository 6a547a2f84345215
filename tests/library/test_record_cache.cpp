// The world-space record cache (src/photons/record_cache.hpp): blended lookups are continuous
// (no seams), exact on constant fields, ignore records facing away, fill each
// record once from its index, never grow; and frames rendered through the
// maps' caches do not depend on which frames came before.
#include "photons/photon_maps_data.hpp"

#include <photonmap/photonmap.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace {

using pm::detail::RecordCache;
using pm::detail::RecordLookup;
using pm::detail::RecordSite;

// Records on a jittered grid in the z = 0 plane, facing +z.
std::vector<RecordSite> plane_sites(int n) {
    std::vector<RecordSite> s;
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const float jx = 0.3f * std::sin(float(i * 7 + j * 13)), jy = 0.3f * std::cos(float(i * 5 + j * 11));
            s.push_back({{float(i) + jx, float(j) + jy, 0.0f}, {0.0f, 0.0f, 1.0f}});
        }
    return s;
}

} // namespace

TEST(RecordCache, ConstantFieldIsReproducedExactly) {
    const auto sites = plane_sites(20);
    const RecordCache cache(sites, RecordLookup{8, 3.0f});
    const auto v = cache.lookup({7.3f, 9.1f, 0.0f}, {0.0f, 0.0f, 1.0f}, [](std::uint32_t) { return glm::vec3(2.5f); });
    ASSERT_TRUE(v.has_value());
    EXPECT_NEAR(v->x, 2.5f, 1e-5f);
}

TEST(RecordCache, BlendIsContinuousAlongALine) {
    // Values that jump between neighbouring records: a k-NN average without
    // the vanishing weights would jump by ~1/k whenever the set changes.
    const auto sites = plane_sites(20);
    const RecordCache cache(sites, RecordLookup{8, 3.0f});
    auto fill = [](std::uint32_t i) { return glm::vec3(float(i % 2)); };
    float prev = -1.0f, max_step = 0.0f;
    const int steps = 4000;
    for (int s = 0; s <= steps; ++s) {
        const float x = 5.0f + 8.0f * float(s) / steps;
        const auto v = cache.lookup({x, 10.2f, 0.0f}, {0.0f, 0.0f, 1.0f}, fill);
        ASSERT_TRUE(v.has_value());
        if (prev >= 0.0f) max_step = std::max(max_step, std::abs(v->x - prev));
        prev = v->x;
    }
    // 8 units in 4000 steps: a continuous blend moves a few 1e-3 per step.
    EXPECT_LT(max_step, 0.02f);
}

TEST(RecordCache, RecordsFacingAwayAreIgnored) {
    const auto sites = plane_sites(10);
    const RecordCache cache(sites, RecordLookup{8, 3.0f});
    const auto v = cache.lookup({4.0f, 4.0f, 0.0f}, {0.0f, 0.0f, -1.0f}, [](std::uint32_t) { return glm::vec3(1.0f); });
    EXPECT_FALSE(v.has_value());
    const auto far = cache.lookup({4.0f, 4.0f, 50.0f}, {0.0f, 0.0f, 1.0f}, [](std::uint32_t) { return glm::vec3(1.0f); });
    EXPECT_FALSE(far.has_value());
}

TEST(RecordCache, FillsEachRecordOnceAndNeverGrows) {
    const auto sites = plane_sites(10);
    const RecordCache cache(sites, RecordLookup{8, 3.0f});
    const std::size_t bytes = cache.bytes();
    std::vector<int> calls(sites.size(), 0);
    auto fill = [&](std::uint32_t i) {
        ++calls[i];
        return glm::vec3(float(i));
    };
    for (int r = 0; r < 3; ++r)
        for (float x = 0.0f; x < 9.0f; x += 0.25f) (void)cache.lookup({x, 4.5f, 0.0f}, {0.0f, 0.0f, 1.0f}, fill);
    EXPECT_GT(cache.filled(), 0u);
    EXPECT_EQ(*std::max_element(calls.begin(), calls.end()), 1);
    EXPECT_EQ(cache.bytes(), bytes);
}

TEST(RecordCache, FramesDoNotDependOnEarlierFrames) {
    const auto scene = pm::Scene::load(PHOTONMAP_SCENES_DIR "/cornell-glass/cornell-glass.gltf");
    pm::PhotonSettings ps;
    ps.global_photons = 20'000;
    ps.caustic_photons = 100'000;
    pm::RenderSettings rs;
    rs.width = rs.height = 32;
    rs.spp = 1;
    rs.max_spp = 5;
    const pm::Camera cam = scene->camera(0);
    const pm::Camera other = pm::Camera::look_at(cam.eye + 0.3f * cam.up, cam.eye + cam.forward, cam.up, cam.yfov);
    // Fresh maps, this pose first.
    const auto fresh = pm::PhotonMaps::build(*scene, ps);
    const pm::Frame a = pm::render(*scene, *fresh, cam, rs);
    // Other maps warmed by another pose (and a thread count) first.
    const auto warm = pm::PhotonMaps::build(*scene, ps);
    (void)pm::render(*scene, *warm, other, rs, {{}, nullptr, {1}});
    const pm::Frame b = pm::render(*scene, *warm, cam, rs);
    EXPECT_EQ(a.layer(pm::Layer::combined).rgb, b.layer(pm::Layer::combined).rgb);
    EXPECT_EQ(fresh->bytes(), warm->bytes());
    ASSERT_TRUE(fresh->data().gather_cache);
    EXPECT_GT(fresh->data().gather_cache->filled(), 0u);
}
