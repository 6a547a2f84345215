// Case 4, scale: the same scene at 1e-4 and 1e4 times its size gives the same
// image. Radiance is scale-invariant when the lights are area lights (radiance)
// and every radius is relative to the scene's diagonal; only float rounding and
// the ray offsets may differ. The scene is built to punish a fixed epsilon: a
// 1%-thin glass slab, a glass sphere, a diffuse box resting on the floor and a
// thin plate, in a closed room with coloured walls.
#include "stress_support.hpp"

#include <gtest/gtest.h>

#include <cstdio>

namespace {

struct Room {
    float scale = 1.0f;
    bool glass = true;
};

// Quad a, b, c, d (CCW from the side `n` points to), scaled.
void quad_facing(pm::test::GltfBuilder& b, float s, glm::vec3 a, glm::vec3 bb, glm::vec3 c, glm::vec3 d, glm::vec3 n,
                 int material) {
    if (glm::dot(glm::cross(bb - a, c - a), n) < 0.0f) std::swap(bb, d);
    b.quad(s * a, s * bb, s * c, s * d, material);
}

std::shared_ptr<const pm::Scene> room(const Room& r) {
    pm::test::GltfBuilder b;
    const float s = r.scale;
    const int white = b.diffuse(glm::vec3(0.7f)), red = b.diffuse({0.7f, 0.1f, 0.1f}),
              green = b.diffuse({0.1f, 0.7f, 0.1f});
    // Walls facing inwards: floor, ceiling, back, front, left (red), right (green).
    quad_facing(b, s, {-1, -1, -1}, {1, -1, -1}, {1, -1, 1}, {-1, -1, 1}, {0, 1, 0}, white);
    quad_facing(b, s, {-1, 1, -1}, {1, 1, -1}, {1, 1, 1}, {-1, 1, 1}, {0, -1, 0}, white);
    quad_facing(b, s, {-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1}, {0, 0, 1}, white);
    quad_facing(b, s, {-1, -1, 1}, {1, -1, 1}, {1, 1, 1}, {-1, 1, 1}, {0, 0, -1}, white);
    quad_facing(b, s, {-1, -1, -1}, {-1, 1, -1}, {-1, 1, 1}, {-1, -1, 1}, {1, 0, 0}, red);
    quad_facing(b, s, {1, -1, -1}, {1, 1, -1}, {1, 1, 1}, {1, -1, 1}, {-1, 0, 0}, green);
    // Area light 1e-3 below the ceiling: radiance, so the image does not depend on scale.
    quad_facing(b, s, {-0.3f, 0.999f, -0.3f}, {0.3f, 0.999f, -0.3f}, {0.3f, 0.999f, 0.3f}, {-0.3f, 0.999f, 0.3f},
                {0, -1, 0}, b.emissive(glm::vec3(8.0f)));
    // A box resting on the floor (its base coplanar with the floor) and a 0.4%-thin plate.
    b.box(s * glm::vec3(-0.7f, -1.0f, -0.6f), s * glm::vec3(-0.2f, -0.3f, -0.1f), white, false);
    b.box(s * glm::vec3(0.1f, -0.204f, -0.7f), s * glm::vec3(0.8f, -0.2f, -0.1f), white, false);
    if (r.glass) {
        b.box(s * glm::vec3(-0.5f, -1.0f, 0.3f), s * glm::vec3(0.1f, -0.2f, 0.31f), b.glass(1.5f), false);
        b.sphere(s * glm::vec3(0.45f, -0.7f, 0.3f), s * 0.3f, b.glass(1.5f), 32);
    }
    b.camera(s * glm::vec3(0.0f, 0.0f, 0.95f), {0, 0, 0, 1}, 1.3f);
    return b.load();
}

pm::Frame render_room(const Room& r, std::uint64_t seed = 1) {
    const auto scene = room(r);
    pm::PhotonSettings ps;
    ps.global_photons = 40'000;
    ps.caustic_photons = 40'000;
    ps.seed = seed;
    const auto maps = pm::PhotonMaps::build(*scene, ps);
    EXPECT_TRUE(pm::stress::photons_ok(*maps));
    pm::RenderSettings rs = pm::stress::small_render(32, 4, 4);
    rs.seed = seed;
    return pm::render(*scene, *maps, scene->camera(0), rs);
}

// Largest relative difference of 8x8-pixel block means of a layer (blocks
// brighter than 5% of the image mean only), against the reference.
double block_difference(const pm::Image& a, const pm::Image& ref) {
    const double floor = 0.05 * pm::stress::mean(ref);
    double worst = 0.0;
    for (int by = 0; by < ref.height; by += 8)
        for (int bx = 0; bx < ref.width; bx += 8) {
            const pm::PixelRect r{bx, by, bx + 8, by + 8};
            const double m_ref = pm::stress::mean(ref, r), m = pm::stress::mean(a, r);
            if (m_ref < floor) continue;
            worst = std::max(worst, std::abs(m - m_ref) / m_ref);
        }
    return worst;
}

} // namespace

TEST(Scale, SameImageFromOneTenThousandthToTenThousandTimesTheSize) {
    const pm::Frame ref = render_room({1.0f});
    ASSERT_TRUE(pm::stress::frame_ok(ref));
    ASSERT_GT(pm::stress::mean(ref.layer(pm::Layer::combined)), 0.05);
    for (float scale : {1e-4f, 1e4f}) {
        SCOPED_TRACE("scale " + std::to_string(scale));
        const pm::Frame f = render_room({scale});
        ASSERT_TRUE(pm::stress::frame_ok(f));
        for (pm::Layer l : {pm::Layer::combined, pm::Layer::direct, pm::Layer::specular, pm::Layer::indirect}) {
            ASSERT_TRUE(f.has(l)) << pm::to_string(l);
            const double d = block_difference(f.layer(l), ref.layer(l));
            std::printf("scale %g %s: worst block difference %.4f\n", scale, pm::to_string(l).c_str(), d);
            // Same seeds: paths only part where float rounding differs, so the
            // blocks agree to well within the noise of a fresh seed (~10%).
            EXPECT_LT(d, 0.04) << pm::to_string(l);
        }
    }
}

TEST(Scale, ThinWallDoesNotLeakAtAnyScale) {
    // Two closed rooms 1e-3 apart (a thin wall); the lights are in the left
    // one, right against the wall, the camera in the right one: no photon may
    // land there and every pixel must stay exactly black. The right room is
    // smaller so that none of its surfaces lies within the gather radius of a
    // left-room surface facing the same way: what could still reach it would
    // have crossed the wall, not leaked through a density estimate.
    for (float scale : {1e-4f, 1.0f, 1e4f}) {
        SCOPED_TRACE("scale " + std::to_string(scale));
        pm::test::GltfBuilder b;
        const float s = scale, t = 5e-4f, x = -t - 1e-3f;
        const int white = b.diffuse(glm::vec3(0.8f));
        b.box(s * glm::vec3(-1, -1, -1), s * glm::vec3(-t, 1, 1), white, true);
        b.box(s * glm::vec3(t, -0.5f, -0.5f), s * glm::vec3(1, 0.5f, 0.5f), white, true);
        // A two-sided panel 1e-3 from the shared wall, and a point light as close.
        quad_facing(b, s, {x, -0.3f, -0.3f}, {x, 0.3f, -0.3f}, {x, 0.3f, 0.3f}, {x, -0.3f, 0.3f}, {-1, 0, 0},
                    b.emissive(glm::vec3(100.0f), glm::vec3(0.0f), true));
        b.point_light(s * glm::vec3(x, 0.4f, 0.0f), glm::vec3(1.0f), 100.0f * s * s);
        b.camera(s * glm::vec3(0.9f, 0.0f, 0.0f), pm::test::look_rotation({-1, 0, 0}), 1.5f);
        const auto scene = b.load();
        pm::PhotonSettings ps;
        ps.global_photons = 50'000;
        const auto maps = pm::PhotonMaps::build(*scene, ps);
        std::size_t leaked = 0;
        for (const auto& p : maps->data().global) leaked += p.position.x > 0.0f;
        EXPECT_EQ(leaked, 0u) << "of " << maps->data().global.size() << " photons";
        const pm::Frame f = pm::render(*scene, *maps, scene->camera(0), pm::stress::small_render(16, 4, 8));
        ASSERT_TRUE(pm::stress::frame_ok(f));
        for (pm::Layer l : pm::kAllLayers)
            if (f.has(l)) EXPECT_EQ(pm::stress::max_value(f.layer(l)), 0.0) << pm::to_string(l);
    }
}

// Numerical on-axis irradiance under a square emitter of half-side a at height h.
double square_emitter_irradiance(double radiance, double a, double h) {
    const int n = 400;
    double e = 0.0;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
            const double x = -a + 2 * a * (i + 0.5) / n, y = -a + 2 * a * (j + 0.5) / n;
            const double d2 = x * x + y * y + h * h;
            e += radiance * h * h / (d2 * d2) * (4 * a * a / (n * n));
        }
    return e;
}

TEST(Scale, SurfaceJustBelowAnAreaLightIsLit) {
    // Regression: shadow rays measured their length from the surface point but
    // started at the offset origin, so they overshot a light within ~0.15 m (all
    // of a 1e-4 m scene) and hit its emitter: no direct light there at all.
    for (float scale : {1e-4f, 1.0f, 1e4f}) {
        for (float h : {0.5f, 0.05f, 0.02f}) {
            SCOPED_TRACE("scale " + std::to_string(scale) + " height " + std::to_string(h));
            pm::test::GltfBuilder b;
            const float s = scale, top = 0.9f - h;
            b.box(s * glm::vec3(-1), s * glm::vec3(1), b.diffuse(glm::vec3(0.5f)), true);
            quad_facing(b, s, {-0.2f, 0.9f, -0.2f}, {0.2f, 0.9f, -0.2f}, {0.2f, 0.9f, 0.2f}, {-0.2f, 0.9f, 0.2f},
                        {0, -1, 0}, b.emissive(glm::vec3(1.0f)));
            b.box(s * glm::vec3(-0.3f, -1.0f, -0.3f), s * glm::vec3(0.3f, top, 0.3f), b.diffuse(glm::vec3(0.5f)), false);
            const glm::vec3 eye(0.0f, top + 0.8f * h, 0.0f);
            b.camera(s * eye, pm::test::look_rotation({0, -1, 0}), 0.02f);
            const auto scene = b.load();
            pm::PhotonSettings ps;
            ps.global_photons = 1000;
            const auto maps = pm::PhotonMaps::build(*scene, ps);
            pm::RenderSettings rs = pm::stress::small_render(4, 4, 1);
            rs.area_samples = 64;
            const pm::Frame f = pm::render(*scene, *maps, scene->camera(0), rs);
            ASSERT_TRUE(pm::stress::frame_ok(f));
            const double expected = 0.5 / M_PI * square_emitter_irradiance(1.0, 0.2, h);
            EXPECT_NEAR(pm::stress::mean(f.layer(pm::Layer::direct)) / expected, 1.0, 0.05);
        }
    }
}
