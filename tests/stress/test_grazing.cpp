// Case 3, grazing incidence: a light almost in the plane of a surface and a
// camera ray almost parallel to a wall. The plane is tilted and away from the
// origin so that its hit points carry rounding error in every coordinate.
// Lit by a directional light of irradiance E0 at angle theta from the normal,
// a Lambertian plane of albedo rho has radiance rho / pi E0 cos(theta) seen
// from anywhere: the direct component is exact (one shadow ray, no noise), so
// any self-shadowing (acne) or leak shows as a wrong pixel.
#include "stress_support.hpp"

#include "render/camera_rays.hpp"

#include <gtest/gtest.h>

#include <optional>

namespace {

constexpr float kRho = 0.6f;
constexpr float kE0 = 2.0f;
constexpr float kHalf = 40.0f;
const glm::vec3 kCentre(7.0f, 3.0f, -5.0f);
const glm::vec3 kNormal = glm::normalize(glm::vec3(0.3f, 1.0f, 0.2f));
const glm::vec3 kT1 = glm::normalize(glm::cross(kNormal, glm::vec3(1, 0, 0)));
const glm::vec3 kT2 = glm::cross(kT1, kNormal);

void tilted_plane(pm::test::GltfBuilder& b, int material) {
    glm::vec3 p[4] = {kCentre + kHalf * (-kT1 - kT2), kCentre + kHalf * (kT1 - kT2),
                      kCentre + kHalf * (kT1 + kT2), kCentre + kHalf * (-kT1 + kT2)};
    if (glm::dot(glm::cross(p[1] - p[0], p[2] - p[0]), kNormal) < 0.0f) std::swap(p[1], p[3]);
    b.quad(p[0], p[1], p[2], p[3], material);
}

// Where the ray meets the plane within its bounds, if it does.
std::optional<glm::vec3> plane_hit(const pm::detail::Ray& r) {
    const float dn = glm::dot(r.dir, kNormal);
    if (std::abs(dn) < 1e-9f) return std::nullopt;
    const float t = glm::dot(kCentre - r.origin, kNormal) / dn;
    if (!(t > 0.0f)) return std::nullopt;
    const glm::vec3 p = r.origin + t * r.dir;
    if (std::abs(glm::dot(p - kCentre, kT1)) > kHalf * 0.999f || std::abs(glm::dot(p - kCentre, kT2)) > kHalf * 0.999f)
        return std::nullopt;
    return p;
}

// The direction a directional light travels, theta from the normal (towards -normal).
glm::vec3 light_dir(double theta_deg) {
    const double th = theta_deg * M_PI / 180.0;
    return glm::normalize(-float(std::cos(th)) * kNormal - float(std::sin(th)) * kT1);
}

struct Lit {
    std::shared_ptr<const pm::Scene> scene;
    pm::Frame frame;
    std::shared_ptr<const pm::PhotonMaps> maps;
};

Lit render_lit(double theta_deg, glm::vec3 eye, glm::vec3 target, float yfov, int size,
               std::uint64_t photons = 20'000) {
    pm::test::GltfBuilder b;
    tilted_plane(b, b.diffuse(glm::vec3(kRho)));
    b.directional_light(pm::test::look_rotation(light_dir(theta_deg)), kE0);
    b.camera(eye, pm::stress::toward(eye, target), yfov);
    Lit l;
    l.scene = b.load();
    pm::PhotonSettings ps;
    ps.global_photons = photons;
    ps.global_k = 64;
    l.maps = pm::PhotonMaps::build(*l.scene, ps);
    l.frame = pm::render(*l.scene, *l.maps, l.scene->camera(0), pm::stress::small_render(size, 4, 4));
    return l;
}

// Checks the direct layer at every pixel whose whole footprint sees the plane.
int check_direct(const Lit& l, double expected, double rel_tol) {
    const pm::Camera cam = l.scene->camera(0);
    const pm::Image& direct = l.frame.layer(pm::Layer::direct);
    const pm::detail::CameraRays rays(cam, direct.width, direct.height);
    int checked = 0;
    for (int y = 0; y < direct.height; ++y)
        for (int x = 0; x < direct.width; ++x) {
            bool inside = true;
            for (int c = 0; c < 4 && inside; ++c) inside = plane_hit(rays.ray(float(x + c % 2), float(y + c / 2))).has_value();
            if (!inside) continue;
            ++checked;
            const float got = pm::stress::pixel(direct, x, y);
            // Absolute slack: float rounding of the plane's normal, ~1e-7 of the head-on value.
            const double tol = rel_tol * expected + 1e-6 * kRho / M_PI * kE0;
            EXPECT_NEAR(got, expected, tol) << "direct at pixel " << x << ", " << y;
            if (std::abs(got - expected) > tol) return checked; // one report is enough
        }
    return checked;
}

} // namespace

TEST(Grazing, DirectLightFollowsTheCosineDownToTheHorizon) {
    const glm::vec3 eye = kCentre + 30.0f * kNormal;
    for (double theta : {0.0, 60.0, 85.0, 89.0, 89.9, 89.99, 90.0}) {
        SCOPED_TRACE("theta " + std::to_string(theta));
        const Lit l = render_lit(theta, eye, kCentre, 0.8f, 24, 5'000);
        ASSERT_TRUE(pm::stress::frame_ok(l.frame));
        ASSERT_TRUE(pm::stress::photons_ok(*l.maps));
        // The cosine of the light as loaded (float rounding of its rotation
        // moves 89.99 degrees by ~1e-3 relative).
        const double cos_t = std::max(0.0, double(glm::dot(-l.scene->lights()[0].direction, kNormal)));
        EXPECT_EQ(check_direct(l, kRho / M_PI * kE0 * cos_t, 1e-3), 24 * 24);
    }
}

TEST(Grazing, LightFromBelowTheHorizonLeavesTheFrontBlack) {
    // The light grazes the back face at 90.5 degrees: nothing may reach the front.
    const glm::vec3 eye = kCentre + 30.0f * kNormal;
    const Lit l = render_lit(90.5, eye, kCentre, 0.8f, 16);
    ASSERT_TRUE(pm::stress::frame_ok(l.frame));
    EXPECT_EQ(pm::stress::max_value(l.frame.layer(pm::Layer::combined)), 0.0);
}

TEST(Grazing, GlobalMapIrradianceFollowsTheCosineAtGrazingIncidence) {
    // Photons arrive at density E0 cos(theta): at 80 degrees, 5.7x sparser than head-on.
    for (double theta : {0.0, 80.0}) {
        SCOPED_TRACE("theta " + std::to_string(theta));
        const Lit l = render_lit(theta, kCentre + 30.0f * kNormal, kCentre, 0.8f, 8, 400'000);
        const double expected = kE0 * std::cos(theta * M_PI / 180.0);
        double sum = 0.0;
        int n = 0;
        for (float u : {-20.0f, -10.0f, 0.0f, 10.0f, 20.0f})
            for (float v : {-20.0f, 0.0f, 20.0f}) {
                const glm::vec3 e = l.maps->data().lookup_irradiance(kCentre + u * kT1 + v * kT2, kNormal);
                EXPECT_NEAR(e.x, expected, 0.3 * expected) << "at " << u << ", " << v;
                sum += e.x;
                ++n;
            }
        EXPECT_NEAR(sum / n / expected, 1.0, 0.08);
    }
}

TEST(Grazing, PointLightAlmostInThePlane) {
    // A point light 1e-3 above the plane: E = I h / d^3, down to 1e-4 of the head-on value.
    const float h = 1e-3f, intensity = 50.0f;
    pm::test::GltfBuilder b;
    tilted_plane(b, b.diffuse(glm::vec3(kRho)));
    const glm::vec3 light = kCentre - 3.0f * kT1 + h * kNormal;
    b.point_light(light, glm::vec3(1.0f), intensity);
    const glm::vec3 eye = kCentre + 10.0f * kNormal;
    b.camera(eye, pm::stress::toward(eye, kCentre), 0.2f);
    const auto scene = b.load();
    pm::PhotonSettings ps;
    ps.global_photons = 20'000;
    const auto maps = pm::PhotonMaps::build(*scene, ps);
    ASSERT_TRUE(pm::stress::photons_ok(*maps));
    const pm::Frame f = pm::render(*scene, *maps, scene->camera(0), pm::stress::small_render(16, 1, 4));
    ASSERT_TRUE(pm::stress::frame_ok(f));
    const pm::Camera cam = scene->camera(0);
    const pm::Image& direct = f.layer(pm::Layer::direct);
    const pm::detail::CameraRays rays(cam, 16, 16);
    for (int y = 0; y < 16; y += 3)
        for (int x = 0; x < 16; x += 3) {
            const auto p = plane_hit(rays.ray(x + 0.5f, y + 0.5f));
            ASSERT_TRUE(p.has_value());
            const glm::vec3 d = light - *p;
            const double dist = glm::length(d);
            const double expected = kRho / M_PI * intensity * glm::dot(d, kNormal) / (dist * dist * dist);
            // One jittered sample per pixel: the footprint is ~0.1 m wide at d ~ 3 m.
            EXPECT_NEAR(pm::stress::pixel(direct, x, y), expected, 0.1 * expected) << "pixel " << x << ", " << y;
        }
}

TEST(Grazing, CameraRayAlmostParallelToTheWallSeesNoAcne) {
    // Eye 5 mm above the plane, looking 1 degree below the horizon: rays meet the
    // wall at down to ~0.5 degrees, tens of metres away, where one float ULP is ~4e-6.
    for (double theta : {0.0, 70.0}) {
        SCOPED_TRACE("theta " + std::to_string(theta));
        const glm::vec3 eye = kCentre - 30.0f * kT1 + 0.005f * kNormal;
        const float pitch = float(1.0 * M_PI / 180.0);
        const glm::vec3 target = eye + std::cos(pitch) * kT1 - std::sin(pitch) * kNormal;
        const Lit l = render_lit(theta, eye, target, 0.15f, 32);
        ASSERT_TRUE(pm::stress::frame_ok(l.frame));
        const double cos_t = std::cos(theta * M_PI / 180.0);
        EXPECT_GT(check_direct(l, kRho / M_PI * kE0 * cos_t, 1e-3), 32 * 8);
    }
}
