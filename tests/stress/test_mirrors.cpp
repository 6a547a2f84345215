// Case 6, mirrors facing mirrors: an infinite corridor is bounded by the
// maximum depths, stays finite, and cannot overflow the stack. In a furnace
// whose two opposite walls are perfect mirrors, radiance is still
// Le / (1 - a) in every direction (a mirror preserves an isotropic field), so
// what a camera sees in the corridor is either that or, where a path ran out
// of depth, less: never more.
#include "stress_support.hpp"

#include <gtest/gtest.h>

namespace {

constexpr float kAlbedo = 0.5f;
constexpr double kFurnaceL = 1.0 / (1.0 - kAlbedo);

// Box [-1, 1]^3 whose x = +-1 walls are mirrors, the others emit Le = 1.
std::shared_ptr<const pm::Scene> mirror_furnace(float roughness, glm::vec3 eye, glm::vec3 dir) {
    pm::test::GltfBuilder b;
    const int wall = b.emissive(glm::vec3(1.0f), glm::vec3(kAlbedo)), mirror = b.mirror(glm::vec3(1.0f), roughness);
    auto face = [&](glm::vec3 a, glm::vec3 bb, glm::vec3 c, glm::vec3 d, glm::vec3 n, int m) {
        if (glm::dot(glm::cross(bb - a, c - a), n) < 0.0f) std::swap(bb, d);
        b.quad(a, bb, c, d, m);
    };
    face({-1, -1, -1}, {1, -1, -1}, {1, -1, 1}, {-1, -1, 1}, {0, 1, 0}, wall);
    face({-1, 1, -1}, {1, 1, -1}, {1, 1, 1}, {-1, 1, 1}, {0, -1, 0}, wall);
    face({-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1}, {0, 0, 1}, wall);
    face({-1, -1, 1}, {1, -1, 1}, {1, 1, 1}, {-1, 1, 1}, {0, 0, -1}, wall);
    face({-1, -1, -1}, {-1, 1, -1}, {-1, 1, 1}, {-1, -1, 1}, {1, 0, 0}, mirror);
    face({1, -1, -1}, {1, 1, -1}, {1, 1, 1}, {1, -1, 1}, {-1, 0, 0}, mirror);
    b.camera(eye, pm::test::look_rotation(dir), 0.6f);
    return b.load();
}

} // namespace

TEST(Mirrors, CorridorInTheFurnaceIsBoundedAndNeverBrighter) {
    // Looking straight at a mirror: the centre ray bounces forever between the two.
    const auto scene = mirror_furnace(0.0f, {0.0f, 0.0f, 0.0f}, {1, 0, 0});
    pm::PhotonSettings ps;
    ps.global_photons = 40'000;
    ps.max_depth = 200;
    const auto maps = pm::PhotonMaps::build(*scene, ps);
    ASSERT_TRUE(pm::stress::photons_ok(*maps));
    // Photons that bounce between the mirrors are stored only on the other walls;
    // a few run out of depth, none gains: stored = Phi / (1 - a) at most.
    const double phi = M_PI * 16.0;
    const double stored = pm::stress::stored_power(maps->data().global).x;
    EXPECT_LT(stored / (phi / (1.0 - kAlbedo)), 1.02);
    EXPECT_GT(stored / (phi / (1.0 - kAlbedo)), 0.95);
    EXPECT_LE(pm::stress::max_photon_power(maps->data().global), float(phi / 40'000.0) * (1.0f + 1e-5f));

    for (int depth : {1, 12, 64}) {
        SCOPED_TRACE("max_specular_depth " + std::to_string(depth));
        pm::RenderSettings rs = pm::stress::small_render(24, 4, 4);
        rs.max_specular_depth = depth;
        rs.area_samples = 4;
        const pm::Frame f = pm::render(*scene, *maps, scene->camera(0), rs);
        ASSERT_TRUE(pm::stress::frame_ok(f));
        const pm::Image& img = f.layer(pm::Layer::combined);
        // Block medians: a reflected path may end next to a box edge and draw a
        // heavy-tailed area-light sample; a systematic gain would move them all.
        EXPECT_LT(pm::stress::mean(img), 1.05 * kFurnaceL);
        for (int by = 0; by < 24; by += 6)
            for (int bx = 0; bx < 24; bx += 6)
                EXPECT_LT(pm::stress::median(img, {bx, by, bx + 6, by + 6}), 1.1 * kFurnaceL)
                    << "block " << bx << ", " << by;
        // The image edges leave the corridor within a few bounces: there it is the furnace.
        if (depth >= 12) EXPECT_NEAR(pm::stress::mean(img, {0, 0, 24, 4}) / kFurnaceL, 1.0, 0.1);
        // The centre pixel is the endless corridor: whatever the depth, it is
        // cut off (0) rather than grown.
        EXPECT_LT(pm::stress::pixel(img, 12, 12), 1.12 * kFurnaceL);
    }
}

TEST(Mirrors, GlossyCorridorStaysFinite) {
    const auto scene = mirror_furnace(0.3f, {0.0f, 0.0f, 0.0f}, glm::normalize(glm::vec3(1.0f, 0.05f, 0.02f)));
    pm::PhotonSettings ps;
    ps.global_photons = 20'000;
    ps.caustic_photons = 20'000;
    ps.max_depth = 1000;
    const auto maps = pm::PhotonMaps::build(*scene, ps);
    ASSERT_TRUE(pm::stress::photons_ok(*maps));
    pm::RenderSettings rs = pm::stress::small_render(16, 2, 2);
    rs.max_specular_depth = 64;
    rs.glossy_samples = 8;
    const pm::Frame f = pm::render(*scene, *maps, scene->camera(0), rs);
    ASSERT_TRUE(pm::stress::frame_ok(f));
    // GGX sampled through visible normals: weights <= 1, so a rough mirror only loses.
    EXPECT_LT(pm::stress::mean(f.layer(pm::Layer::combined)), 1.05 * kFurnaceL);
}

TEST(Mirrors, ClosedMirrorBoxEndsAtMaxDepth) {
    // Six perfect mirrors around a point light: no photon is ever stored or
    // absorbed; each path ends at max_depth. A diffuse ball gives the camera
    // something to see in the endless reflections.
    for (bool ball : {false, true}) {
        SCOPED_TRACE(ball ? "with a diffuse ball" : "mirrors only");
        pm::test::GltfBuilder b;
        b.box({-1, -1, -1}, {1, 1, 1}, b.mirror(glm::vec3(1.0f)), true);
        if (ball) b.sphere({0.3f, -0.4f, -0.2f}, 0.2f, b.diffuse(glm::vec3(0.5f)), 16);
        b.point_light({-0.2f, 0.3f, 0.1f}, glm::vec3(1.0f), 1.0f);
        b.camera({0.0f, 0.0f, 0.5f}, {0, 0, 0, 1}, 1.0f);
        const auto scene = b.load();
        pm::PhotonSettings ps;
        ps.global_photons = 2'000;
        ps.caustic_photons = 2'000;
        ps.max_depth = 1000;
        ps.global_map = pm::Toggle::on;
        ps.caustics = pm::Toggle::on;
        const auto maps = pm::PhotonMaps::build(*scene, ps);
        ASSERT_TRUE(pm::stress::photons_ok(*maps));
        if (!ball) {
            EXPECT_EQ(maps->stats().global_stored, 0u);
            EXPECT_EQ(maps->stats().caustic_stored, 0u);
        } else {
            // Every photon ends on the ball or at max depth: at most Phi / (1 - 0.5).
            EXPECT_LT(pm::stress::stored_power(maps->data().global).x, 4.0 * M_PI / 0.5 * 1.05);
        }
        pm::RenderSettings rs = pm::stress::small_render(16, 2, 2);
        rs.max_specular_depth = 64;
        const pm::Frame f = pm::render(*scene, *maps, scene->camera(0), rs);
        ASSERT_TRUE(pm::stress::frame_ok(f));
        if (!ball) EXPECT_EQ(pm::stress::max_value(f.layer(pm::Layer::combined)), 0.0);
        else EXPECT_GT(pm::stress::max_value(f.layer(pm::Layer::combined)), 0.0);
    }
}
