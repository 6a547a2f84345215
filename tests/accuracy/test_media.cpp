// Beer-Lambert absorption inside KHR_materials_volume solids, on every
// segment, against closed forms written here from the
// extension's definition, not from the library:
//
//   sigma_a = -ln(attenuationColor) / attenuationDistance,   T(d) = exp(-sigma_a d)
//
// and exact dielectric Fresnel at normal incidence, R = ((n - 1) / (n + 1))^2,
// for each interface crossed (specularColor 1, so F0 = R).
#include "../support/gltf_builder.hpp"

#include <photonmap/photonmap.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace {

constexpr double kIor = 1.5;
const glm::dvec3 kAttenuationColor(0.5, 0.7, 0.9);
constexpr double kAttenuationDistance = 1.0;

glm::dvec3 sigma_a() { return -glm::log(kAttenuationColor) / kAttenuationDistance; }
glm::dvec3 beer(double d) { return glm::exp(-sigma_a() * d); }
double fresnel_normal() { return std::pow((kIor - 1.0) / (kIor + 1.0), 2.0); }

int absorbing_glass(pm::test::GltfBuilder& b) {
    return b.raw_material(
        {{"pbrMetallicRoughness", {{"baseColorFactor", {1, 1, 1, 1}}, {"metallicFactor", 0.0}, {"roughnessFactor", 0.0}}},
         {"extensions",
          {{"KHR_materials_transmission", {{"transmissionFactor", 1.0}}},
           {"KHR_materials_ior", {{"ior", kIor}}},
           {"KHR_materials_volume",
            {{"thicknessFactor", 1.0},
             {"attenuationDistance", kAttenuationDistance},
             {"attenuationColor", {kAttenuationColor.x, kAttenuationColor.y, kAttenuationColor.z}}}}}}});
}

glm::dvec3 mean(const pm::Image& img) {
    glm::dvec3 sum(0.0);
    for (std::size_t i = 0; i < img.rgb.size(); i += 3) sum += glm::dvec3(img.rgb[i], img.rgb[i + 1], img.rgb[i + 2]);
    return sum / double(img.rgb.size() / 3);
}

void expect_relative(const glm::dvec3& got, const glm::dvec3& want, double tol, const char* what) {
    for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(got[c] / want[c], 1.0, tol) << what << " channel " << c << ": " << got[c] << " rendered, "
                                                << want[c] << " closed form";
    std::printf("%s: rendered %.5f %.5f %.5f, closed form %.5f %.5f %.5f\n", what, got.x, got.y, got.z, want.x,
                want.y, want.z);
}

} // namespace

// The camera at (0, 0, 0.5) inside the glass box [-1, 1]^3 looks along -Z
// (a 0.05 rad view, so every ray is within 1.5 degrees of the normal) at an
// emissive wall of radiance Le.
//  - Wall outside at z = -3: the ray runs 1.5 in the glass, leaves through
//    z = -1 (transmittance 1 - R); the part reflected there runs 2 to the far
//    face and 2 back before it leaves, and so on. Radiance entering the glass
//    is compressed by n^2 (L / n^2 is invariant across the interface):
//      L = n^2 Le (1 - R) T(1.5) / (1 - R^2 T(4)).
//  - Wall inside at z = -0.5 (facing the camera): L = Le T(1), no interface.
// No light is involved but the wall itself, so the camera's first segment
// inside the medium is all that is tested: that segment must be attenuated too.
TEST(Media, CameraInsideAbsorbingGlassSeesAnEmitterAttenuatedByItsMedium) {
    constexpr double kLe = 2.0;
    for (const bool inside : {false, true}) {
        SCOPED_TRACE(inside ? "emitter inside the glass" : "emitter outside the glass");
        pm::test::GltfBuilder b;
        b.box({-1, -1, -1}, {1, 1, 1}, absorbing_glass(b), false);
        const float z = inside ? -0.5f : -3.0f, s = inside ? 0.9f : 10.0f;
        b.quad({-s, -s, z}, {s, -s, z}, {s, s, z}, {-s, s, z}, b.emissive(glm::vec3(float(kLe))));
        const auto scene = b.load();
        EXPECT_TRUE(scene->effects().media.enabled);
        pm::PhotonSettings ps;
        ps.global_photons = 1000;
        ps.caustic_photons = 1000;
        const auto maps = pm::PhotonMaps::build(*scene, ps);
        const pm::Camera cam = pm::Camera::look_at({0, 0, 0.5f}, {0, 0, -1}, {0, 1, 0}, 0.05f);
        pm::RenderSettings rs;
        rs.width = rs.height = 8;
        rs.spp = 4;
        const pm::Frame f = pm::render(*scene, *maps, cam, rs);
        EXPECT_EQ(f.non_finite_samples, 0u);
        const double r = fresnel_normal();
        const glm::dvec3 want = inside ? kLe * beer(1.0)
                                       : kIor * kIor * kLe * (1.0 - r) * beer(1.5) / (glm::dvec3(1.0) - r * r * beer(4.0));
        expect_relative(mean(f.layer(pm::Layer::combined)), want, 0.01,
                        inside ? "emitter at 1 inside the glass" : "emitter outside, 1.5 of glass and one interface");
    }
}

// A diffuse plane (albedo 0.5) at y = 0.4 inside the absorbing slab
// [-2, 2] x [0, 1] x [-2, 2], under a directional light of irradiance E
// straight down. The light enters the top face at normal incidence and runs
// 0.6 through the medium to the plane: irradiance E (1 - R) T(0.6), all of it
// through the caustic map (paths L S D), since shadow rays stop at glass. The
// camera, inside the slab at y = 0.9, looks straight down at the plane through
// 0.5 more of the medium (0.5 / cos along slanted pixels):
//      caustic layer = albedo / pi E (1 - R) T(0.6) T(0.5 / cos).
TEST(Media, DiffusePlaneInsideAbsorbingSlabReceivesAttenuatedCaustic) {
    constexpr double kE = 3.0, kAlbedo = 0.5;
    pm::test::GltfBuilder b;
    b.box({-2, 0, -2}, {2, 1, 2}, absorbing_glass(b), false);
    const float s = 1.9f, y = 0.4f;
    b.quad({-s, y, -s}, {-s, y, s}, {s, y, s}, {s, y, -s}, b.diffuse(glm::vec3(float(kAlbedo))));
    b.directional_light(pm::test::look_rotation({0, -1, 0}), float(kE));
    const auto scene = b.load();
    ASSERT_TRUE(scene->effects().media.enabled);
    pm::PhotonSettings ps;
    ps.global_photons = 20000;
    ps.caustic_photons = 2000000;
    const auto maps = pm::PhotonMaps::build(*scene, ps);
    // 90 degrees down from y = 0.9: the view covers the plane's central 1 x 1, far from its edges.
    const float fov = float(M_PI / 2.0);
    const pm::Camera cam = pm::Camera::look_at({0, 0.9f, 0}, {0, 0, 0}, {0, 0, -1}, fov);
    constexpr int kSize = 24;
    pm::RenderSettings rs;
    rs.width = rs.height = kSize;
    rs.spp = 4;
    rs.max_spp = 4;
    rs.caustic_k = 256;
    const pm::Frame f = pm::render(*scene, *maps, cam, rs);
    ASSERT_TRUE(f.has(pm::Layer::caustic));
    EXPECT_EQ(f.non_finite_samples, 0u);

    // The closed form per pixel, averaged over a 4 x 4 grid of its footprint.
    const double t = std::tan(0.5 * double(fov)), h = 0.5;
    glm::dvec3 want(0.0);
    for (int py = 0; py < kSize; ++py)
        for (int px = 0; px < kSize; ++px)
            for (int j = 0; j < 4; ++j)
                for (int i = 0; i < 4; ++i) {
                    const double sx = (2.0 * (px + (i + 0.5) / 4.0) / kSize - 1.0) * t;
                    const double sy = (1.0 - 2.0 * (py + (j + 0.5) / 4.0) / kSize) * t;
                    const double path = h * std::sqrt(1.0 + sx * sx + sy * sy); // h / cos
                    want += kAlbedo / M_PI * kE * (1.0 - fresnel_normal()) * beer(0.6) * beer(path);
                }
    want /= double(kSize * kSize * 16);
    expect_relative(mean(f.layer(pm::Layer::caustic)), want, 0.02, "caustic on the plane inside the slab");
    // No light reaches the plane by a shadow ray (the glass stops it): direct stays 0, not unattenuated.
    if (f.has(pm::Layer::direct)) EXPECT_EQ(mean(f.layer(pm::Layer::direct)).x, 0.0);
}
