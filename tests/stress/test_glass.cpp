// Case 5, glass: Fresnel at and beyond the critical angle, total internal
// reflection inside a sphere, IOR 1 (the glass must vanish), IOR 3, a slab
// whose faces are coplanar with the floor and with another slab, nested and
// touching dielectrics, and photons trapped by TIR.
//
// The energy oracle is the furnace: inside a closed box whose walls emit Le
// and reflect with albedo a, radiance is Le / (1 - a) in every direction, so a
// lossless dielectric placed in it is invisible. Any energy gain or loss at a
// glass surface shows as a pixel that is not Le / (1 - a).
#include "stress_support.hpp"

#include "shading/fresnel.hpp"
#include "shading/scatter.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cstdint>

namespace {

constexpr float kAlbedo = 0.5f;
constexpr double kFurnaceL = 1.0 / (1.0 - kAlbedo); // Le = 1

// The camera sees no edge of the box: there a wall point's shadow ray to the
// adjacent wall has a 1/d^2 tail that makes a small block's mean unreliable.
pm::test::GltfBuilder furnace_box(glm::vec3 eye = {0.0f, 0.0f, 0.5f}, glm::vec3 dir = {0, 0, -1}) {
    pm::test::GltfBuilder b;
    b.box({-1, -1, -1}, {1, 1, 1}, b.emissive(glm::vec3(1.0f), glm::vec3(kAlbedo)), true);
    b.camera(eye, pm::test::look_rotation(dir), 1.0f);
    return b;
}

struct FurnaceView {
    pm::Frame frame;
    std::shared_ptr<const pm::PhotonMaps> maps;
};

FurnaceView render_furnace(const pm::test::GltfBuilder& b, std::uint64_t caustic_photons = 600'000) {
    const auto scene = b.load();
    pm::PhotonSettings ps;
    ps.global_photons = 40'000;
    ps.caustic_photons = caustic_photons;
    ps.max_depth = 100;
    FurnaceView v;
    v.maps = pm::PhotonMaps::build(*scene, ps);
    EXPECT_TRUE(pm::stress::photons_ok(*v.maps));
    pm::RenderSettings rs = pm::stress::small_render(24, 4, 8);
    rs.caustic_k = 128; // the caustic map carries all light seen through glass here
    rs.area_samples = 4;
    v.frame = pm::render(*scene, *v.maps, scene->camera(0), rs);
    EXPECT_TRUE(pm::stress::frame_ok(v.frame));
    return v;
}

// Every 6x6 block of the combined image within tol of Le / (1 - a).
void expect_invisible(const pm::Frame& f, double tol) {
    const pm::Image& img = f.layer(pm::Layer::combined);
    EXPECT_NEAR(pm::stress::mean(img) / kFurnaceL, 1.0, tol / 2) << "image mean";
    for (int by = 0; by < img.height; by += 6)
        for (int bx = 0; bx < img.width; bx += 6) {
            const double m = pm::stress::mean(img, {bx, by, bx + 6, by + 6});
            EXPECT_NEAR(m / kFurnaceL, 1.0, tol) << "block " << bx << ", " << by;
        }
}

} // namespace

TEST(Glass, FresnelAtAndBeyondTheCriticalAngle) {
    using pm::detail::fresnel_dielectric;
    using pm::detail::refract;
    for (float ior : {1.0001f, 1.5f, 3.0f, 10.0f}) {
        SCOPED_TRACE("ior " + std::to_string(ior));
        const float eta = 1.0f / ior; // leaving the glass
        const float cos_c = std::sqrt(1.0f - eta * eta);
        glm::vec3 out;
        // At the critical angle (to float rounding) both agree on whether it is TIR.
        for (int ulps = -4; ulps <= 4; ++ulps) {
            const float c = std::bit_cast<float>(std::bit_cast<std::int32_t>(cos_c) + ulps);
            const glm::vec3 d(std::sqrt(1.0f - c * c), 0.0f, -c);
            EXPECT_EQ(fresnel_dielectric(c, eta) == 1.0f, !refract(d, {0, 0, 1}, eta, out)) << "cos " << c;
        }
        // Beyond it: total reflection, no refracted ray.
        for (float c : {cos_c * 0.9999f, 0.5f * cos_c, 1e-6f, 0.0f}) {
            EXPECT_EQ(fresnel_dielectric(c, eta), 1.0f) << "cos " << c;
            const glm::vec3 d(std::sqrt(1.0f - c * c), 0.0f, -c);
            EXPECT_FALSE(refract(d, {0, 0, 1}, eta, out)) << "cos " << c;
        }
        // Just inside it and at every other angle: R in [0, 1], a unit refracted ray.
        for (int i = 0; i <= 1000; ++i) {
            const float c = std::min(1.0f, cos_c * 1.0001f + (1.0f - cos_c) * float(i) / 1000.0f);
            for (float e : {eta, ior}) {
                const float r = fresnel_dielectric(c, e);
                ASSERT_TRUE(r >= 0.0f && r <= 1.0f) << "cos " << c << " eta " << e << " R " << r;
            }
            const float r = fresnel_dielectric(c, eta);
            const glm::vec3 d(std::sqrt(std::max(0.0f, 1.0f - c * c)), 0.0f, -c);
            if (r < 1.0f) {
                ASSERT_TRUE(refract(d, {0, 0, 1}, eta, out)) << "cos " << c;
                ASSERT_NEAR(glm::length(out), 1.0f, 1e-5f);
                ASSERT_LT(out.z, 0.0f);
            }
        }
    }
    // IOR 1: no reflection at any angle, the ray goes straight on.
    for (float c : {1.0f, 0.5f, 0.01f}) {
        EXPECT_LT(fresnel_dielectric(c, 1.0f), 1e-6f);
        glm::vec3 out;
        const glm::vec3 d(std::sqrt(1.0f - c * c), 0.0f, -c);
        ASSERT_TRUE(refract(d, {0, 0, 1}, 1.0f, out));
        EXPECT_NEAR(glm::length(out - d), 0.0f, 1e-6f);
    }
}

TEST(Glass, CoefficientsNeverExceedTheTransmissionWeight) {
    // s + t at a hit equals the material's transmission weight (plus its own s):
    // the Fresnel split moves energy between reflection and refraction, never adds.
    for (bool thin : {false, true})
        for (float ior : {1.0f, 1.5f, 3.0f}) {
            pm::Material m;
            m.metallic = 0.0f;
            m.transmission = 1.0f;
            m.ior = ior;
            m.thin_walled = thin;
            for (bool front : {true, false})
                for (int i = 0; i <= 200; ++i) {
                    const float c = float(i) / 200.0f;
                    pm::detail::Surface s;
                    s.p = glm::vec3(0.0f);
                    s.ng = s.ns = {0, 0, 1};
                    s.front = front;
                    s.material = &m;
                    s.params = pm::detail::params_from_factors(m);
                    const glm::vec3 dir(std::sqrt(1.0f - c * c), 0.0f, front ? -c : c);
                    const auto k = pm::detail::GltfBsdf(s, dir).albedo();
                    ASSERT_GE(k.s.x, 0.0f);
                    ASSERT_GE(k.t.x, 0.0f);
                    ASSERT_LE(k.s.x + k.t.x, 1.0f + 1e-6f) << "ior " << ior << " cos " << c;
                    ASSERT_GE(k.s.x + k.t.x, 1.0f - 1e-6f) << "ior " << ior << " cos " << c;
                }
        }
}

TEST(Glass, LosslessSphereVanishesInTheFurnace) {
    for (float ior : {1.0f, 1.5f, 3.0f}) {
        SCOPED_TRACE("ior " + std::to_string(ior));
        pm::test::GltfBuilder b = furnace_box();
        b.sphere({0.0f, 0.0f, -0.3f}, 0.3f, b.glass(ior), 32);
        const FurnaceView v = render_furnace(b);
        expect_invisible(v.frame, 0.12);
    }
}

TEST(Glass, SlabWithCoplanarFacesNeverGainsEnergy) {
    // A solid slab of zero thickness (its two faces coplanar); two slabs
    // stacked so that the top of one is coplanar with the bottom of the other.
    // A ray crosses only the one of two coincident faces that it meets (the
    // other lies within the spawn offset). Camera paths carry radiance, which
    // a refraction scales by (n_i / n_t)^2 from the media the path is in: a
    // face it skips on the way out leaves it "inside" glass it has left, and
    // what it sees there reads 1 / n^2 of the furnace (a skipped way in, or
    // leaving a solid it never entered, changes nothing). Such input is
    // ill-posed, but no light is created: every block is at most the furnace,
    // at least 1 / n^2 of it, and the photons (flux) conserve energy.
    for (int variant : {0, 1}) {
        SCOPED_TRACE(variant == 0 ? "zero thickness" : "stacked");
        pm::test::GltfBuilder b = furnace_box({0.0f, 0.3f, -0.2f}, {0, -1, 0});
        const int glass = b.glass(1.5f);
        if (variant == 0) {
            b.quad({-0.6f, -0.2f, -0.6f}, {-0.6f, -0.2f, 0.2f}, {0.6f, -0.2f, 0.2f}, {0.6f, -0.2f, -0.6f}, glass);
            b.quad({-0.6f, -0.2f, -0.6f}, {0.6f, -0.2f, -0.6f}, {0.6f, -0.2f, 0.2f}, {-0.6f, -0.2f, 0.2f}, glass);
        } else {
            b.box({-0.6f, -0.8f, -0.6f}, {0.6f, -0.5f, 0.2f}, glass, false);
            b.box({-0.6f, -0.5f, -0.6f}, {0.6f, -0.3f, 0.2f}, glass, false);
        }
        const FurnaceView v = render_furnace(b);
        const pm::Image& img = v.frame.layer(pm::Layer::combined);
        const double lowest = 1.0 / (1.5 * 1.5);
        EXPECT_LT(pm::stress::mean(img), 1.03 * kFurnaceL);
        EXPECT_GT(pm::stress::mean(img), lowest * kFurnaceL);
        // 0.15 above for noise at the slab's edge (one 6x6 corner block sat at
        // 0.88 of the furnace when the slab was invisible).
        for (int by = 0; by < img.height; by += 6)
            for (int bx = 0; bx < img.width; bx += 6) {
                const double m = pm::stress::mean(img, {bx, by, bx + 6, by + 6}) / kFurnaceL;
                EXPECT_LT(m, 1.15) << "block " << bx << ", " << by;
                EXPECT_GT(m, lowest - 0.15) << "block " << bx << ", " << by;
            }
        const double phi = M_PI * 24.0;
        EXPECT_NEAR(pm::stress::stored_power(v.maps->data().global).x / (phi / (1.0 - kAlbedo)), 1.0, 0.03);
    }
}

TEST(Glass, SlabRestingOnTheFloorNeverGainsEnergy) {
    // The slab's bottom face is coplanar with the floor (z-fighting): a ray
    // leaving the glass there is pushed past both faces and may tunnel out of
    // the box, so some light is lost (ill-posed input), but none is created.
    // A ray that meets the floor instead sees it in optical contact with the
    // glass: the floor's radiance into the glass is the furnace's, and it
    // leaves the top face as 1 / n^2 of it (L / n^2 is invariant), so the
    // image mean lies between 1 / n^2 of the furnace and the furnace.
    pm::test::GltfBuilder b = furnace_box({0.0f, 0.3f, -0.2f}, {0, -1, 0});
    b.box({-0.6f, -1.0f, -0.6f}, {0.6f, -0.5f, 0.2f}, b.glass(1.5f), false);
    const FurnaceView v = render_furnace(b);
    const pm::Image& img = v.frame.layer(pm::Layer::combined);
    EXPECT_LT(pm::stress::mean(img), 1.03 * kFurnaceL);
    EXPECT_GT(pm::stress::mean(img), 1.0 / (1.5 * 1.5) * kFurnaceL);
    for (int by = 0; by < img.height; by += 6)
        for (int bx = 0; bx < img.width; bx += 6)
            EXPECT_LT(pm::stress::mean(img, {bx, by, bx + 6, by + 6}), 1.15 * kFurnaceL) << "block " << bx << ", " << by;
    const double phi = M_PI * 24.0;
    EXPECT_LT(pm::stress::stored_power(v.maps->data().global).x, phi / (1.0 - kAlbedo) * 1.02);
}

TEST(Glass, NestedAndTouchingDielectricsConserveFlux) {
    // A sphere inside a sphere and two spheres touching at a point: every
    // interface is treated as glass-air (exterior 1.0), so the furnace is not
    // exactly invisible, but flux is conserved: stored power = Phi / (1 - a).
    pm::test::GltfBuilder b = furnace_box();
    b.sphere({0.0f, 0.0f, -0.2f}, 0.5f, b.glass(1.5f), 32);
    b.sphere({0.0f, 0.0f, -0.2f}, 0.25f, b.glass(2.0f), 24);
    b.sphere({0.0f, -0.75f, -0.2f}, 0.25f, b.glass(1.3f), 24); // touches the outer sphere
    const FurnaceView v = render_furnace(b, 200'000);
    const double phi = M_PI * 24.0;
    const glm::dvec3 stored = pm::stress::stored_power(v.maps->data().global);
    EXPECT_NEAR(stored.x / (phi / (1.0 - kAlbedo)), 1.0, 0.03);
    EXPECT_LE(pm::stress::max_photon_power(v.maps->data().global), float(phi / 40'000.0) * (1.0f + 1e-5f));
    // Seen only through glass, every pixel is a specular path that may end next
    // to a box edge and draw a 1/d^2 firefly from the area light (sampled by
    // area): judge the mean and each 6x6 block's median, which one cannot move.
    const pm::Image& img = v.frame.layer(pm::Layer::combined);
    EXPECT_NEAR(pm::stress::mean(img) / kFurnaceL, 1.0, 0.1);
    for (int by = 0; by < img.height; by += 6)
        for (int bx = 0; bx < img.width; bx += 6)
            EXPECT_NEAR(pm::stress::median(img, {bx, by, bx + 6, by + 6}) / kFurnaceL, 1.0, 0.2)
                << "median of block " << bx << ", " << by;
}

TEST(Glass, IorOneGlassIsTheSameImageAsNoGlass) {
    // In an ordinary lit room, not a furnace: the sphere's shadow in the direct
    // layer is filled by the caustic map instead, so compare block means.
    auto room = [](bool with_glass) {
        pm::test::GltfBuilder b;
        b.box({-1, -1, -1}, {1, 1, 1}, b.diffuse(glm::vec3(0.6f)), true);
        b.quad({-0.4f, 0.99f, -0.4f}, {0.4f, 0.99f, -0.4f}, {0.4f, 0.99f, 0.4f}, {-0.4f, 0.99f, 0.4f},
               b.emissive(glm::vec3(5.0f)));
        if (with_glass) b.sphere({0.0f, -0.5f, -0.2f}, 0.45f, b.glass(1.0f), 32);
        b.camera({0.0f, 0.0f, 0.95f}, {0, 0, 0, 1}, 1.2f);
        return b.load();
    };
    const auto plain = room(false), glass = room(true);
    pm::PhotonSettings ps;
    ps.global_photons = 60'000;
    ps.caustic_photons = 400'000;
    const auto maps_plain = pm::PhotonMaps::build(*plain, ps);
    const auto maps_glass = pm::PhotonMaps::build(*glass, ps);
    pm::RenderSettings rs = pm::stress::small_render(24, 4, 8);
    rs.caustic_k = 128;
    const pm::Frame a = pm::render(*plain, *maps_plain, plain->camera(0), rs);
    const pm::Frame g = pm::render(*glass, *maps_glass, glass->camera(0), rs);
    ASSERT_TRUE(pm::stress::frame_ok(a));
    ASSERT_TRUE(pm::stress::frame_ok(g));
    const pm::Image& ia = a.layer(pm::Layer::combined);
    const pm::Image& ig = g.layer(pm::Layer::combined);
    EXPECT_NEAR(pm::stress::mean(ig) / pm::stress::mean(ia), 1.0, 0.03);
    for (int by = 0; by < 24; by += 6)
        for (int bx = 0; bx < 24; bx += 6) {
            const pm::PixelRect r{bx, by, bx + 6, by + 6};
            EXPECT_NEAR(pm::stress::mean(ig, r) / pm::stress::mean(ia, r), 1.0, 0.12) << "block " << bx << ", " << by;
        }
}

TEST(Glass, PhotonsTrappedByTotalInternalReflectionStopAtMaxDepth) {
    // A point light inside a glass sphere at 0.9 R: every photon leaving it at
    // more than asin(1 / (0.9 n)) = 48 degrees from the radial direction meets
    // the wall beyond the critical angle and, on a perfect sphere, forever so.
    // The build must end (max_depth bounds the path), store nothing inside the
    // glass, and never let a photon carry more than its share.
    pm::test::GltfBuilder b;
    b.box({-2, -2, -2}, {2, 2, 2}, b.diffuse(glm::vec3(0.5f)), true);
    b.sphere({0, 0, 0}, 1.0f, b.glass(1.5f), 64);
    b.point_light({0.9f, 0.0f, 0.0f}, glm::vec3(1.0f), 10.0f);
    const auto scene = b.load();
    for (int max_depth : {16, 1000}) {
        SCOPED_TRACE("max_depth " + std::to_string(max_depth));
        pm::PhotonSettings ps;
        // 2k photons: since the loader turns the builder's sphere the way its
        // normals face (it was wound inside out, so the glass was never entered
        // from outside), the trapped ones really run to max_depth = 1000.
        constexpr std::uint64_t kPhotons = 2'000;
        ps.global_photons = kPhotons;
        ps.caustic_photons = kPhotons;
        ps.max_depth = max_depth;
        const auto maps = pm::PhotonMaps::build(*scene, ps);
        ASSERT_TRUE(pm::stress::photons_ok(*maps));
        const double phi = 4.0 * M_PI * 10.0;
        EXPECT_LE(pm::stress::max_photon_power(maps->data().global), float(phi / double(kPhotons)) * (1.0f + 1e-5f));
        EXPECT_LE(pm::stress::max_photon_power(maps->data().caustic), float(phi / double(kPhotons)) * (1.0f + 1e-5f));
        // Stored power is at most what a closed box of albedo 0.5 can hold.
        EXPECT_LT(pm::stress::stored_power(maps->data().global).x, phi / (1.0 - 0.5) * 1.03);
        for (const auto& p : maps->data().global) ASSERT_GT(glm::length(p.position), 1.5f) << "stored inside the glass";
    }
}

TEST(Glass, CameraInsideGlassSeesTotalInternalReflection) {
    // Looking out from inside a glass sphere: beyond 42 degrees every camera
    // ray is totally reflected, bounded by max_specular_depth, never a NaN.
    pm::test::GltfBuilder b;
    b.box({-2, -2, -2}, {2, 2, 2}, b.diffuse(glm::vec3(0.5f)), true);
    b.quad({-0.5f, 1.99f, -0.5f}, {0.5f, 1.99f, -0.5f}, {0.5f, 1.99f, 0.5f}, {-0.5f, 1.99f, 0.5f},
           b.emissive(glm::vec3(5.0f)));
    b.sphere({0, 0, 0}, 1.0f, b.glass(1.5f), 64);
    b.camera({0.0f, 0.0f, 0.8f}, {0, 0, 0, 1}, 2.5f);
    const auto scene = b.load();
    pm::PhotonSettings ps;
    ps.global_photons = 20'000;
    ps.caustic_photons = 50'000;
    const auto maps = pm::PhotonMaps::build(*scene, ps);
    for (int depth : {0, 12, 64}) {
        pm::RenderSettings rs = pm::stress::small_render(16, 2, 2);
        rs.max_specular_depth = depth;
        const pm::Frame f = pm::render(*scene, *maps, scene->camera(0), rs);
        ASSERT_TRUE(pm::stress::frame_ok(f)) << "max_specular_depth " << depth;
        if (depth > 0) EXPECT_GT(pm::stress::mean(f.layer(pm::Layer::specular)), 0.0);
    }
}
