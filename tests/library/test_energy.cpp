// Energy bookkeeping: photons share the lights' power exactly, and a closed
// box of albedo a stores Phi / (1 - a) in total (every diffuse hit is stored).
#include "../support/gltf_builder.hpp"

#include "photons/photon_maps_data.hpp"
#include "photons/photon_tracer.hpp"
#include <photonmap/photonmap.hpp>

#include <gtest/gtest.h>

TEST(Energy, PhotonCountsFollowPowerAndSumExactly) {
    std::vector<pm::Light> lights(3);
    lights[0].power = glm::vec3(1.0f);
    lights[1].power = glm::vec3(2.0f);
    lights[2].power = glm::vec3(0.0f);
    const auto n = pm::detail::allocate_photons(lights, 1001);
    EXPECT_EQ(n[0] + n[1] + n[2], 1001u);
    EXPECT_EQ(n[2], 0u);
    EXPECT_NEAR(double(n[1]) / double(n[0]), 2.0, 0.01);
}

TEST(Energy, ClosedBoxStoresPhiOverOneMinusAlbedo) {
    for (float albedo : {0.3f, 0.7f}) {
        pm::test::GltfBuilder b;
        b.box({-1, -1, -1}, {1, 1, 1}, b.diffuse(glm::vec3(albedo)), true);
        b.point_light({0.1f, 0.2f, -0.3f}, glm::vec3(1.0f), 5.0f);
        const auto scene = b.load();
        pm::PhotonSettings ps;
        ps.global_photons = 100'000;
        ps.max_depth = 200;
        const auto maps = pm::PhotonMaps::build(*scene, ps);
        glm::dvec3 stored(0.0);
        for (const auto& p : maps->data().global) stored += glm::dvec3(p.power);
        const double phi = 4.0 * M_PI * 5.0;
        // Russian roulette keeps the expectation: Phi (1 + a + a^2 + ...).
        EXPECT_NEAR(stored.x / (phi / (1.0 - albedo)), 1.0, 0.02) << "albedo " << albedo;
        EXPECT_DOUBLE_EQ(stored.x, stored.y);
    }
}

TEST(Energy, EveryStoredPhotonIsFiniteAndPositive) {
    const auto scene = pm::Scene::load(PHOTONMAP_SCENES_DIR "/cornell-glass/cornell-glass.gltf");
    pm::PhotonSettings ps;
    ps.global_photons = 50'000;
    ps.caustic_photons = 200'000;
    const auto maps = pm::PhotonMaps::build(*scene, ps);
    ASSERT_GT(maps->data().caustic.size(), 0u);
    for (const auto* v : {&maps->data().global, &maps->data().caustic})
        for (const auto& p : *v) {
            ASSERT_TRUE(std::isfinite(p.power.x) && std::isfinite(p.power.y) && std::isfinite(p.power.z));
            ASSERT_GE(std::min(p.power.x, std::min(p.power.y, p.power.z)), 0.0f);
        }
}
