// Radiance across a refracting interface: L / n^2 is invariant along a ray,
// so radiance entering a medium of index n from air is multiplied by
// T n^2 and radiance leaving it by T / n^2. Camera paths and gather rays
// carry radiance and take the factor; photons carry flux and do not.
//
// The scene: a diffuse floor (albedo rho = 0.05, [-0.99, 0.99]^2 at y = -0.5)
// inside the clear glass cube [-1, 1]^3 (ior 1.5, KHR_materials_volume), a
// directional sun of irradiance E straight down, and an orthographic camera
// above the cube looking straight down at the floor's centre. Without the
// cube the floor reads rho / pi E.
//  - The sun enters the top face at normal incidence, T(0) = 1 - R(0) with
//    R(0) = ((n - 1) / (n + 1))^2 = 0.04, and keeps its flux per area: the
//    floor's irradiance from it is T(0) E (through the caustic map).
//  - Trapped light: of the light the floor reflects (exitance rho E_f), a
//    fraction P returns to it after internal reflections at the cube's faces,
//    so E_f = T(0) E / (1 - rho P). P lies between 0 and the slab's value,
//    int_0^1 R_int(mu) 2 mu dmu = 1 - (1 - R_ext_avg) / n^2 = 0.596 (faces
//    around the floor as perfect mirrors beyond the critical angle; R_int is
//    exact Fresnel from inside, 1 beyond 41.8 degrees). In the cube, every
//    reflection keeps |d_x|, |d_y|, |d_z| of a direction, so a direction escapes
//    only through the faces normal to its one component above cos 41.8 = 0.745:
//    the cosine lobe's 2 x 14.8 % that is that steep sideways leaves through the
//    side faces, which a numerical walk of the unfolded cube (exact Fresnel at
//    every face, start points uniform on the floor, returns counted within
//    0.15 m of the centre) puts at P = 0.30 at the centre. The trapped term
//    1 / (1 - rho P) is 1.015 (bounds 1.000 .. 1.031).
//  - The floor's radiance inside the glass, rho / pi E_f, leaves through the
//    top face at normal incidence as T(0) / n^2 of itself.
// Ratio to the floor without glass:
//   T(0)^2 / n^2 / (1 - rho P) = 0.9216 / 2.25 x 1.015 = 0.4157 (0.4096 .. 0.4222).
// Before the radiance factor it read T(0)^2 x 1.015 = 0.935, n^2 too bright.
#include "../support/gltf_builder.hpp"

#include <photonmap/photonmap.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace {

constexpr double kIor = 1.5;
constexpr double kRho = 0.05;
constexpr float kSun = 3.0f;

} // namespace

TEST(Refraction, DiffuseFloorInsideGlassIsSeenAtTSquaredOverNSquared) {
    pm::test::GltfBuilder b;
    b.box({-1, -1, -1}, {1, 1, 1}, b.glass(float(kIor)), false);
    const float s = 0.99f, y = -0.5f;
    b.quad({-s, y, -s}, {-s, y, s}, {s, y, s}, {s, y, -s}, b.diffuse(glm::vec3(float(kRho))));
    b.directional_light(pm::test::look_rotation({0, -1, 0}), kSun);
    b.ortho_camera({0, 3, 0}, pm::test::look_rotation({0, -1, 0}), 0.3f);
    const auto scene = b.load();
    pm::PhotonSettings ps;
    ps.global_photons = 400'000;
    ps.caustic_photons = 2'000'000;
    const auto maps = pm::PhotonMaps::build(*scene, ps);
    pm::RenderSettings rs;
    rs.width = rs.height = 16;
    rs.spp = rs.max_spp = 4;
    rs.gather_rays = 16;
    const pm::Frame f = pm::render(*scene, *maps, scene->camera(0), rs);
    EXPECT_EQ(f.non_finite_samples, 0u);
    const double got = pm::mean_rgb(f.layer(pm::Layer::combined)).y / (kRho / M_PI * kSun);

    const double r0 = std::pow((kIor - 1.0) / (kIor + 1.0), 2.0), t0 = 1.0 - r0;
    const double trapped = 1.0 / (1.0 - kRho * 0.30);
    const double want = t0 * t0 / (kIor * kIor) * trapped;
    std::printf("floor inside glass / floor alone: rendered %.4f, derived %.4f (%+.2f %%)\n", got, want,
                100.0 * (got / want - 1.0));
    EXPECT_NEAR(got / want, 1.0, 0.03);
}
