// The caustic record cache against the closed form. A diffuse floor (albedo
// rho, y = 0) under the clear glass slab [-2, 2] x [0.5, 1] x [-2, 2] (ior 1.5),
// a directional sun of irradiance E straight down. Every path to the floor is
// vertical: through the top face (1 - R), then bounces between the two faces
// inside (R^2 each round trip) before it leaves through the bottom (1 - R):
//   E_floor = E (1 - R)^2 / (1 - R^2) = E (1 - R) / (1 + R),  R = ((n - 1) / (n + 1))^2,
// all of it through the caustic map (paths L S+ D; shadow rays stop at glass).
// An orthographic camera in the gap (y = 0.3) looks straight down at the
// floor's central 2 x 2 m: caustic layer = rho / pi E_floor, with the records
// (the default) and without them. Before, the records read +1.5 % high: each
// was estimated at its own caustic photon, which it counted at the cone
// filter's full weight.
#include "../support/gltf_builder.hpp"

#include <photonmap/photonmap.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace {

constexpr double kIor = 1.5;
constexpr double kRho = 0.5;
constexpr float kSun = 2.0f;

} // namespace

TEST(CausticCache, RecordsMatchTheSlabCausticOverSeeds) {
    pm::test::GltfBuilder b;
    b.box({-2, 0.5f, -2}, {2, 1, 2}, b.glass(float(kIor)), false);
    const float s = 3.0f;
    b.quad({-s, 0, -s}, {-s, 0, s}, {s, 0, s}, {s, 0, -s}, b.diffuse(glm::vec3(float(kRho))));
    b.directional_light(pm::test::look_rotation({0, -1, 0}), kSun);
    b.ortho_camera({0, 0.3f, 0}, pm::test::look_rotation({0, -1, 0}), 1.0f);
    const auto scene = b.load();
    const double r = std::pow((kIor - 1.0) / (kIor + 1.0), 2.0);
    const double want = kRho / M_PI * kSun * (1.0 - r) / (1.0 + r);

    double sum_on = 0.0, sum_off = 0.0;
    constexpr int kSeeds = 4;
    for (int seed = 1; seed <= kSeeds; ++seed) {
        pm::PhotonSettings ps;
        ps.global_photons = 20'000;
        ps.caustic_photons = 2'000'000;
        ps.seed = std::uint64_t(seed);
        const auto maps = pm::PhotonMaps::build(*scene, ps);
        pm::RenderSettings rs;
        rs.width = rs.height = 32;
        rs.spp = rs.max_spp = 4;
        rs.gather_rays = 1;
        rs.seed = std::uint64_t(seed);
        double got[2];
        for (const bool caches : {true, false}) {
            pm::RenderOptions ro;
            ro.record_caches = caches;
            ro.photons_view = false;
            const pm::Frame f = pm::render(*scene, *maps, scene->camera(0), rs, ro);
            EXPECT_TRUE(f.has(pm::Layer::caustic));
            got[caches ? 0 : 1] = pm::mean_rgb(f.layer(pm::Layer::caustic)).y / want;
        }
        std::printf("seed %d: caustic layer / closed form: records %.4f, no records %.4f\n", seed, got[0], got[1]);
        EXPECT_NEAR(got[0], 1.0, 0.01) << "records, seed " << seed;
        sum_on += got[0];
        sum_off += got[1];
    }
    std::printf("mean over %d seeds: records %.4f, no records %.4f\n", kSeeds, sum_on / kSeeds, sum_off / kSeeds);
    EXPECT_NEAR(sum_on / kSeeds, 1.0, 0.005) << "records";
    EXPECT_NEAR(sum_off / kSeeds, 1.0, 0.005) << "no records";
}
