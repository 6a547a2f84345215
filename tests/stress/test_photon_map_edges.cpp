// Case 8, photon map edge cases: k larger than the number of photons, all k
// nearest photons at one point (radius 0 must not divide by zero), an empty
// caustic map, a single photon, vanishing gather radii. (10 million photons:
// test_photon_map_memory.cpp.)
#include "stress_support.hpp"

#include "photons/kd_tree.hpp"
#include "photons/radiance_estimate.hpp"

#include <gtest/gtest.h>

namespace {

std::shared_ptr<const pm::Scene> lit_floor(bool glass = false) {
    pm::test::GltfBuilder b;
    b.box({-1, -1, -1}, {1, 1, 1}, b.diffuse(glm::vec3(0.5f)), true);
    b.point_light({0.0f, 0.5f, 0.0f}, glm::vec3(1.0f), 10.0f);
    if (glass) b.sphere({0.3f, -0.5f, 0.0f}, 0.3f, b.glass(1.5f), 16);
    b.camera({0.0f, 0.0f, 0.9f}, {0, 0, 0, 1}, 1.2f);
    return b.load();
}

pm::Frame render_small(const pm::Scene& scene, const pm::PhotonMaps& maps, int caustic_k = 64) {
    pm::RenderSettings rs = pm::stress::small_render(12, 2, 4);
    rs.caustic_k = caustic_k;
    return pm::render(scene, maps, scene.camera(0), rs);
}

pm::detail::Photon photon_at(glm::vec3 p, float power) {
    return {p, glm::vec3(power), {0, -1, 0}, {0, 1, 0}};
}

} // namespace

TEST(PhotonMapEdges, KLargerThanThePhotonCount) {
    // 10000 nearest of ~100 photons: the estimate falls back to the full
    // max-radius disc, sum / (pi R^2), instead of inflating a sparse region.
    std::vector<pm::detail::Photon> photons;
    for (int i = 0; i < 100; ++i) photons.push_back(photon_at({0.01f * float(i % 10), 0.0f, 0.01f * float(i / 10)}, 1.0f));
    const pm::detail::PhotonStore store(photons, 1, pm::detail::RngDomain::tests);
    const pm::detail::EstimateQuery q{{0.05f, 0.0f, 0.05f}, {0, 1, 0}, 10000, 1.0f};
    const glm::vec3 e = pm::detail::estimate_irradiance(store, q);
    EXPECT_NEAR(e.x, 100.0f / float(M_PI), 1e-3f);

    // Through the whole pipeline: global_k and caustic_k far above the counts.
    const auto scene = lit_floor(true);
    pm::PhotonSettings ps;
    ps.global_photons = 300;
    ps.caustic_photons = 300;
    ps.global_k = 10000;
    const auto maps = pm::PhotonMaps::build(*scene, ps);
    ASSERT_TRUE(pm::stress::photons_ok(*maps));
    const pm::Frame f = render_small(*scene, *maps, 10000);
    ASSERT_TRUE(pm::stress::frame_ok(f));
}

TEST(PhotonMapEdges, AllNearestPhotonsAtOnePoint) {
    // 100k photons stacked on one point: the kd-tree builds (no endless split),
    // and r = 0 is floored instead of dividing by zero.
    std::vector<pm::detail::Photon> photons(100'000, photon_at({0.25f, 0.0f, -0.5f}, 1e-3f));
    const pm::detail::PhotonStore store(photons, 1, pm::detail::RngDomain::tests);
    for (auto filter : {pm::detail::EstimateFilter::box, pm::detail::EstimateFilter::cone}) {
        const pm::detail::EstimateQuery at{{0.25f, 0.0f, -0.5f}, {0, 1, 0}, 64, 0.1f, filter};
        const glm::vec3 e = pm::detail::estimate_irradiance(store, at);
        ASSERT_TRUE(std::isfinite(e.x) && e.x > 0.0f);
        // The floor is 1e-6 of the max disc area: 64 photons over pi (1e-4)^2.
        EXPECT_LE(e.x, 64 * 1e-3f * 3.0f / (float(M_PI) * 1e-8f) * 1.001f);
        const pm::detail::EstimateQuery near{{0.26f, 0.0f, -0.5f}, {0, 1, 0}, 64, 0.1f, filter};
        const glm::vec3 e2 = pm::detail::estimate_irradiance(store, near);
        ASSERT_TRUE(std::isfinite(e2.x) && e2.x >= 0.0f);
    }
    std::vector<pm::detail::Neighbor> found;
    store.tree().knn({0.25f, 0.0f, -0.5f}, 64, 1.0f, found);
    EXPECT_EQ(found.size(), 64u);

    // Through the pipeline: a spot light with a 1e-3 rad cone piles every photon
    // into a disc 2e-3 m wide on the floor, where 64 photons lie closer than
    // the radius floor. (Below ~3e-4 rad, cos(outer) rounds to 1 in float and
    // the light has no power, consistently for photons and shadow rays.)
    pm::test::GltfBuilder b;
    b.box({-1, -1, -1}, {1, 1, 1}, b.diffuse(glm::vec3(0.5f)), true);
    b.spot_light({0.0f, 0.0f, 0.0f}, pm::test::look_rotation({0, -1, 0}), 1e6f, 0.0f, 1e-3f);
    b.camera({0.0f, 0.0f, 0.0f}, pm::test::look_rotation({0, -1, 0}), 0.01f);
    const auto scene = b.load();
    pm::PhotonSettings ps;
    ps.global_photons = 20'000;
    const auto maps = pm::PhotonMaps::build(*scene, ps);
    ASSERT_TRUE(pm::stress::photons_ok(*maps));
    const pm::Frame f = render_small(*scene, *maps);
    ASSERT_TRUE(pm::stress::frame_ok(f));
    EXPECT_GT(pm::stress::max_value(f.layer(pm::Layer::photons)), 0.0);
}

TEST(PhotonMapEdges, EmptyCausticMap) {
    // Caustics forced on in a scene without any specular surface, and in one
    // with glass but no caustic photons: the map is empty, the layer absent.
    for (bool glass : {false, true}) {
        SCOPED_TRACE(glass ? "glass, 0 caustic photons" : "no specular surface");
        const auto scene = lit_floor(glass);
        pm::PhotonSettings ps;
        ps.global_photons = 2000;
        ps.caustic_photons = glass ? 0 : 10'000;
        ps.caustics = pm::Toggle::on;
        const auto maps = pm::PhotonMaps::build(*scene, ps);
        EXPECT_EQ(maps->stats().caustic_stored, 0u);
        const pm::Frame f = render_small(*scene, *maps);
        ASSERT_TRUE(pm::stress::frame_ok(f));
        EXPECT_FALSE(f.has(pm::Layer::caustic));
    }
}

TEST(PhotonMapEdges, OnePhoton) {
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
        const auto scene = lit_floor(true);
        pm::PhotonSettings ps;
        ps.global_photons = 1;
        ps.caustic_photons = 1;
        ps.global_k = 1;
        ps.seed = seed;
        const auto maps = pm::PhotonMaps::build(*scene, ps);
        ASSERT_TRUE(pm::stress::photons_ok(*maps));
        EXPECT_EQ(maps->stats().global_emitted, 1u);
        EXPECT_LE(maps->stats().irradiance_points, 1u + maps->stats().global_stored / 4);
        const pm::Frame f = render_small(*scene, *maps, 1);
        ASSERT_TRUE(pm::stress::frame_ok(f)) << "seed " << seed;
    }
}

TEST(PhotonMapEdges, VanishingGatherRadii) {
    // Radii down to 1e-20 of the diagonal: squared, below the float denormals.
    const auto scene = lit_floor(true);
    for (double radius : {1e-3, 1e-9, 1e-20}) {
        SCOPED_TRACE("radius " + std::to_string(radius));
        pm::PhotonSettings ps;
        ps.global_photons = 5000;
        ps.caustic_photons = 5000;
        ps.global_radius = radius;
        const auto maps = pm::PhotonMaps::build(*scene, ps);
        ASSERT_TRUE(pm::stress::photons_ok(*maps));
        pm::RenderSettings rs = pm::stress::small_render(8, 1, 2);
        rs.caustic_radius = radius;
        const pm::Frame f = pm::render(*scene, *maps, scene->camera(0), rs);
        ASSERT_TRUE(pm::stress::frame_ok(f));
    }
}
