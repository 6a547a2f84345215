// Diffuse furnace, flat in k: a closed box whose inner walls emit Le and
// reflect diffusely with albedo a. Radiance is Le / (1 - a) everywhere, and
// the photons (global-map) layer - the precomputed irradiance estimate at the
// first diffuse hit, times a / pi - must read the reflected part a Le / (1 - a)
// whatever the number k of photons per estimate. An estimate that counts the
// photon it is centred on reads high by about k / (k - 1) ... k / (k - 2)
// (about +15 % at k = 8, +7 % at 16, +2 % at 64).
#include "../support/gltf_builder.hpp"

#include <photonmap/photonmap.hpp>

#include <gtest/gtest.h>

#include <cstdio>

namespace {

constexpr float kLe = 1.0f;
constexpr float kAlbedo = 0.5f;

} // namespace

TEST(DiffuseFurnace, GlobalMapLayerIsFlatInK) {
    pm::test::GltfBuilder b;
    b.box({-1, -1, -1}, {1, 1, 1}, b.emissive(glm::vec3(kLe), glm::vec3(kAlbedo)), true);
    const auto scene = b.load();
    const double want = kAlbedo * kLe / (1.0 - kAlbedo);
    // From the centre (yfov 0.8) the view covers |x|, |y| < 0.42 of the -Z wall: no edges.
    const pm::Camera cam = pm::Camera::look_at({0, 0, 0}, {0, 0, -1}, {0, 1, 0}, 0.8f);
    for (const int k : {8, 16, 64}) {
        SCOPED_TRACE("k = " + std::to_string(k));
        pm::PhotonSettings ps;
        ps.global_photons = 400'000;
        ps.global_k = k;
        ps.irradiance_stride = 1; // every stored photon carries an estimate: the layer averages many
        const auto maps = pm::PhotonMaps::build(*scene, ps);
        pm::RenderSettings rs;
        rs.width = rs.height = 48;
        rs.spp = 4;
        rs.gather_rays = 1;
        const pm::Frame f = pm::render(*scene, *maps, cam, rs);
        ASSERT_TRUE(f.has(pm::Layer::photons));
        const glm::dvec3 got = pm::mean_rgb(f.layer(pm::Layer::photons));
        std::printf("k = %2d: photons layer %.4f, a Le / (1 - a) = %.4f (%+.2f %%)\n", k, got.x, want,
                    100.0 * (got.x / want - 1.0));
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c] / want, 1.0, 0.01) << "channel " << c;
    }
}
