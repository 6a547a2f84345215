// A point light over a large diffuse plane: irradiance E = I cos(theta) / d^2
// (= Phi cos(theta) / (4 pi d^2)) from the global map and from the direct component.
#include "../support/gltf_builder.hpp"

#include "photons/photon_maps_data.hpp"
#include "photons/radiance_estimate.hpp"
#include <photonmap/photonmap.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace {

constexpr float kHeight = 1.0f;
constexpr float kIntensity = 10.0f; // W/sr
constexpr float kAlbedo = 0.5f;

std::shared_ptr<const pm::Scene> plane_scene() {
    pm::test::GltfBuilder b;
    const float s = 50.0f;
    b.quad({-s, 0, -s}, {-s, 0, s}, {s, 0, s}, {s, 0, -s}, b.diffuse(glm::vec3(kAlbedo)));
    b.point_light({0, kHeight, 0}, glm::vec3(1.0f), kIntensity);
    b.camera({0, 3, 0}, pm::test::look_rotation({0, -1, 0}), 1.2f);
    return b.load();
}

float analytic_e(float x) {
    const float d2 = x * x + kHeight * kHeight;
    return kIntensity * (kHeight / std::sqrt(d2)) / d2;
}

// Mean relative error of the global-map irradiance at points along x.
double map_error(const pm::Scene& scene, std::uint64_t photons, std::uint64_t seed) {
    pm::PhotonSettings ps;
    ps.global_photons = photons;
    ps.caustics = pm::Toggle::off;
    ps.seed = seed;
    const auto maps = pm::PhotonMaps::build(scene, ps);
    const auto& d = maps->data();
    double err = 0.0;
    const float xs[] = {0.0f, 0.3f, 0.6f, 1.0f};
    for (float x : xs) {
        // k grows with the photon count (k ~ N / 200 keeps the disc radius
        // fixed, ~0.14 m at x = 0): the noise falls as 1/sqrt(k) while the
        // bias stays small, so the estimate converges. A fixed k would not.
        const pm::detail::EstimateQuery q{{x, 0.0f, 0.0f}, {0, 1, 0}, std::size_t(photons / 200), 0.5f};
        const glm::vec3 e = pm::detail::estimate_irradiance(d.global, q);
        err += std::abs(e.x - analytic_e(x)) / analytic_e(x);
    }
    return err / 4.0;
}

} // namespace

TEST(AnalyticPlane, GlobalMapIrradianceMatchesInverseSquareLaw) {
    const auto scene = plane_scene();
    const double err = map_error(*scene, 400'000, 1);
    EXPECT_LT(err, 0.04) << "mean relative error of the global-map irradiance";
}

TEST(AnalyticPlane, GlobalMapErrorShrinksAsPhotonsGrow) {
    const auto scene = plane_scene();
    // Averaged over seeds so that noise cannot reverse the order by chance.
    double small = 0.0, large = 0.0;
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
        small += map_error(*scene, 20'000, seed);
        large += map_error(*scene, 400'000, seed);
    }
    EXPECT_LT(large, 0.6 * small);
}

TEST(AnalyticPlane, DirectComponentMatchesInverseSquareLaw) {
    const auto scene = plane_scene();
    pm::PhotonSettings ps;
    ps.global_photons = 1000;
    ps.caustics = pm::Toggle::off;
    const auto maps = pm::PhotonMaps::build(*scene, ps);
    pm::RenderSettings rs;
    rs.width = rs.height = 65;
    rs.spp = 4;
    const pm::Camera cam = scene->camera(0);
    const pm::Frame f = pm::render(*scene, *maps, cam, rs);
    const pm::Image& direct = f.layer(pm::Layer::direct);
    // Pixel (px, 32) looks at the plane point with x found by intersecting its centre ray.
    const float t = std::tan(0.5f * cam.yfov);
    for (int px : {32, 40, 50, 60}) {
        const float sx = (2.0f * (px + 0.5f) / rs.width - 1.0f) * t;
        const float x = 3.0f * sx; // camera 3 m above the plane, looking down, right = +x
        const float expected = kAlbedo / float(M_PI) * analytic_e(x);
        const float got = direct.rgb[(std::size_t(32) * rs.width + px) * 3];
        EXPECT_NEAR(got, expected, 0.02f * expected) << "pixel " << px << " x " << x;
    }
}
