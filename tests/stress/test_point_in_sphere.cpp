// Case 2: a point light of intensity I inside a closed diffuse sphere of
// radius R and albedo rho. Direct irradiance is I cos / d^2; every reflected
// bounce spreads uniformly over a sphere (its form factor is dA / (4 pi R^2)),
// so the indirect irradiance is the same everywhere, wherever the light is:
//   E_ind = Phi rho / ((1 - rho) 4 pi R^2) = I rho / ((1 - rho) R^2).
// Radiance is rho / pi times irradiance (pbrt's check: I = pi at the centre,
// rho = 0.5, R = 1 gives L = 1 everywhere).
#include "stress_support.hpp"

#include "sampling/rng.hpp"

#include <glm/vec2.hpp>

#include <gtest/gtest.h>

namespace {

constexpr float kR = 1.0f;
constexpr float kRho = 0.5f;

struct SphereCase {
    glm::vec3 light;
    float intensity;
};

std::shared_ptr<const pm::Scene> sphere_scene(const SphereCase& c) {
    pm::test::GltfBuilder b;
    b.sphere({0, 0, 0}, kR, b.diffuse(glm::vec3(kRho)), 64, true);
    b.point_light(c.light, glm::vec3(1.0f), c.intensity);
    b.camera({0, 0, 0}, {0, 0, 0, 1}, 0.9f);
    return b.load();
}

// Irradiance at x on the sphere (x = R * unit), direct and indirect.
glm::dvec2 analytic_e(const SphereCase& c, glm::vec3 x) {
    const glm::vec3 n = -glm::normalize(x);
    const glm::vec3 to_light = c.light - x;
    const double d2 = glm::dot(to_light, to_light);
    const double cos_t = glm::dot(n, to_light) / std::sqrt(d2);
    return {c.intensity * cos_t / d2, c.intensity * kRho / ((1.0 - kRho) * kR * kR)};
}

std::shared_ptr<const pm::PhotonMaps> build(const pm::Scene& scene, int k = 64) {
    pm::PhotonSettings ps;
    ps.global_photons = 100'000;
    ps.global_k = k;
    ps.max_depth = 64; // 0.5^64: nothing lost to the depth limit
    return pm::PhotonMaps::build(scene, ps);
}

} // namespace

TEST(PointInSphere, CentredLightGivesUnitRadianceEverywhere) {
    const SphereCase c{{0, 0, 0}, float(M_PI)};
    const auto scene = sphere_scene(c);
    const auto maps = build(*scene);
    ASSERT_TRUE(pm::stress::photons_ok(*maps));
    const pm::Frame f = pm::render(*scene, *maps, scene->camera(0), pm::stress::small_render(20, 4, 16));
    ASSERT_TRUE(pm::stress::frame_ok(f));
    EXPECT_NEAR(pm::stress::mean(f.layer(pm::Layer::direct)), 0.5, 0.01);
    EXPECT_NEAR(pm::stress::mean(f.layer(pm::Layer::indirect)), 0.5, 0.03);
    EXPECT_NEAR(pm::stress::mean(f.layer(pm::Layer::combined)), 1.0, 0.04);
    EXPECT_NEAR(pm::stress::mean(f.layer(pm::Layer::photons)), 1.0, 0.05);
}

TEST(PointInSphere, OffCentreLightMatchesAnalyticIrradianceAtEveryPoint) {
    const SphereCase c{{0.25f, -0.2f, 0.3f}, 2.0f};
    const auto scene = sphere_scene(c);
    // k = 256: a point estimate's noise is ~1 / sqrt(k) = 6%.
    const auto maps = build(*scene, 256);
    ASSERT_TRUE(pm::stress::photons_ok(*maps));

    // The global-map irradiance at points spread over the whole sphere.
    pm::detail::Rng rng(3, pm::detail::RngDomain::tests, 0);
    double err_sum = 0.0;
    int n = 0;
    for (int i = 0; i < 300; ++i) {
        glm::vec3 u;
        do u = {2 * rng.uniform() - 1, 2 * rng.uniform() - 1, 2 * rng.uniform() - 1};
        while (glm::dot(u, u) > 1.0f || glm::dot(u, u) < 1e-4f);
        u = glm::normalize(u);
        const glm::vec3 x = u * (kR * 0.999f); // just inside the tessellated sphere
        const glm::dvec2 e = analytic_e(c, x);
        const glm::vec3 got = maps->data().lookup_irradiance(x, -u);
        ASSERT_TRUE(std::isfinite(got.x) && got.x >= 0.0f);
        const double rel = std::abs(got.x - (e.x + e.y)) / (e.x + e.y);
        EXPECT_LT(rel, 0.3) << "at " << x.x << ", " << x.y << ", " << x.z;
        err_sum += rel;
        ++n;
    }
    EXPECT_LT(err_sum / n, 0.06) << "mean relative error of the global-map irradiance";

    // The rendered components per pixel: direct exact, indirect uniform.
    const pm::RenderSettings rs = pm::stress::small_render(16, 4, 16);
    const pm::Camera cam = scene->camera(0);
    const pm::Frame f = pm::render(*scene, *maps, cam, rs);
    ASSERT_TRUE(pm::stress::frame_ok(f));
    const float t = std::tan(0.5f * cam.yfov);
    const glm::vec3 right = glm::normalize(glm::cross(cam.forward, cam.up));
    double ind_sum = 0.0, ind_expected = 0.0;
    for (int y = 0; y < rs.height; ++y)
        for (int x = 0; x < rs.width; ++x) {
            const float sx = (2.0f * (x + 0.5f) / rs.width - 1.0f) * t;
            const float sy = (1.0f - 2.0f * (y + 0.5f) / rs.height) * t;
            const glm::vec3 p = kR * glm::normalize(cam.forward + sx * right + sy * cam.up);
            const glm::dvec2 e = analytic_e(c, p);
            const double direct = kRho / M_PI * e.x, indirect = kRho / M_PI * e.y;
            EXPECT_NEAR(pm::stress::pixel(f.layer(pm::Layer::direct), x, y), direct, 0.02 * direct)
                << "direct at pixel " << x << ", " << y;
            EXPECT_NEAR(pm::stress::pixel(f.layer(pm::Layer::indirect), x, y), indirect, 0.2 * indirect)
                << "indirect at pixel " << x << ", " << y;
            ind_sum += pm::stress::pixel(f.layer(pm::Layer::indirect), x, y);
            ind_expected += indirect;
        }
    EXPECT_NEAR(ind_sum / ind_expected, 1.0, 0.05) << "mean indirect";
}
