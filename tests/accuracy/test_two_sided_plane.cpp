// The global map's estimate on a thin surface lit from both sides. A
// double-sided Lambert plane (albedo rho, y = 0, [-3, 3]^2) under a sun of
// irradiance E straight down and, for the two-sided case, a second one
// straight up: each side receives E, so the top reads rho / pi E whatever
// the bottom receives. The camera looks straight down at the central
// 4 x 4 m; the photons layer is the global map's precomputed irradiance at
// the nearest photon there (through the gather's roulette: rho / pi E).
// Before, the two-sided plane read 0.983-0.986 of it against 1.003 for one
// side: the k nearest photons, whose farthest sets the disc, were counted
// from both sides, and the estimate then dropped those of the other side.
#include "../support/gltf_builder.hpp"

#include <photonmap/photonmap.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace {

constexpr double kRho = 0.5;
constexpr float kSun = 2.0f;

double photons_layer(bool both_sides, std::uint64_t seed) {
    pm::test::GltfBuilder b;
    const float s = 3.0f;
    b.quad({-s, 0, -s}, {-s, 0, s}, {s, 0, s}, {s, 0, -s}, b.diffuse(glm::vec3(float(kRho))));
    b.directional_light(pm::test::look_rotation({0, -1, 0}), kSun);
    if (both_sides) b.directional_light(pm::test::look_rotation({0, 1, 0}), kSun);
    b.ortho_camera({0, 2, 0}, pm::test::look_rotation({0, -1, 0}), 2.0f);
    const auto scene = b.load();
    pm::PhotonSettings ps;
    ps.global_photons = both_sides ? 1'000'000 : 500'000; // the same photons per side
    ps.caustics = pm::Toggle::off;
    ps.seed = seed;
    const auto maps = pm::PhotonMaps::build(*scene, ps);
    pm::RenderSettings rs;
    rs.width = rs.height = 32;
    rs.spp = rs.max_spp = 4;
    rs.gather_rays = 1;
    rs.seed = seed;
    const pm::Frame f = pm::render(*scene, *maps, scene->camera(0), rs);
    EXPECT_TRUE(f.has(pm::Layer::photons));
    return pm::mean_rgb(f.layer(pm::Layer::photons)).y / (kRho / M_PI * kSun);
}

} // namespace

TEST(TwoSidedPlane, GlobalEstimateIsTheSameLitFromOneSideOrBoth) {
    double one = 0.0, both = 0.0;
    constexpr int kSeeds = 4;
    for (int seed = 1; seed <= kSeeds; ++seed) {
        const double a = photons_layer(false, std::uint64_t(seed)), c = photons_layer(true, std::uint64_t(seed));
        std::printf("seed %d: photons layer / (rho / pi E): one side %.4f, both sides %.4f\n", seed, a, c);
        one += a / kSeeds;
        both += c / kSeeds;
    }
    std::printf("mean: one side %.4f, both sides %.4f\n", one, both);
    EXPECT_NEAR(one, 1.0, 0.01) << "lit from one side";
    EXPECT_NEAR(both, 1.0, 0.01) << "lit from both sides";
}
