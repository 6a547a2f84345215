// Mixed-material furnace: the inside of a closed sphere whose wall emits Le
// (one-sided, inwards) and is a glTF metallic-roughness mix
//   f = (1 - m) C / pi  +  m F(v.h) [mirror or GGX lobe],  F = C + (1 - C)(1 - v.h)^5
// (specularFactor 0: the dielectric part is pure Lambert), seen from the centre.
//
// Derivation for the smooth mirror (roughness 0). A chord of a sphere meets
// the wall at the same angle theta at both ends, and a mirror keeps that
// angle, so by symmetry the radiance leaving any wall point depends only on
// mu = cos(theta): L(mu). The radiance arriving along a chord at angle mu is
// the radiance leaving its other end at the same angle, L(mu). Hence
//   L(mu) = Le + s(mu) L(mu) + d E,   s(mu) = m F(mu), d = (1 - m) C,
// where E = integral over the hemisphere of L cos / pi = int_0^1 L(mu) 2 mu dmu.
// So L(mu) = (Le + d E) / (1 - s(mu)); putting that into E:
//   E = (Le + d E) J,   J = int_0^1 2 mu / (1 - s(mu)) dmu   =>   E = Le J / (1 - d J),
// and the camera at the centre sees every wall point at normal incidence:
//   L(1) = (Le + d E) / (1 - m C) = Le / ((1 - d J) (1 - m C)).
// (Constant s instead of Fresnel gives J = 1 / (1 - s) and the plain
// Le / (1 - d - s): 5 for d = s = 0.4.)
// Gather rays that dropped the mirror part of the walls would read this scene
// low by about 19 / 11 / 3.5 % against 5.09 / 3.38 / 2.02.
//
// Rough lobes have no closed form; their answer is bounded below by the
// diffuse walk alone, Le / (1 - d), and above by energy conservation, a lobe
// reflecting at most its Fresnel weight <= 1: Le / (1 - (d + m)). As the
// roughness falls the answer converges to the mirror's.
#include "../support/gltf_builder.hpp"

#include <photonmap/photonmap.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace {

constexpr float kLe = 1.0f;
constexpr float kMetallic = 0.5f;
const glm::vec3 kColor(0.8f, 0.7f, 0.5f);

// L(1) for one channel of base colour c (Simpson's rule on J).
double mirror_answer(double c) {
    const double m = kMetallic, d = (1.0 - m) * c;
    auto integrand = [&](double mu) { return 2.0 * mu / (1.0 - m * (c + (1.0 - c) * std::pow(1.0 - mu, 5.0))); };
    constexpr int n = 2000;
    double j = integrand(0.0) + integrand(1.0);
    for (int i = 1; i < n; ++i) j += (i % 2 ? 4.0 : 2.0) * integrand(double(i) / n);
    j /= 3.0 * n;
    return kLe / ((1.0 - d * j) * (1.0 - m * c));
}

glm::dvec3 centre_radiance(float roughness) {
    pm::test::GltfBuilder b;
    const int wall = b.raw_material(
        {{"pbrMetallicRoughness", {{"baseColorFactor", {kColor.x, kColor.y, kColor.z, 1.0}},
                                   {"metallicFactor", kMetallic}, {"roughnessFactor", roughness}}},
         {"emissiveFactor", {1.0, 1.0, 1.0}},
         {"doubleSided", true}, // only the inside is seen; the wall emits on both sides
         {"extensions", {{"KHR_materials_emissive_strength", {{"emissiveStrength", kLe}}},
                         {"KHR_materials_specular", {{"specularFactor", 0.0}}}}}});
    // Fine tessellation: the interpolated normals are radial to ~1e-4, so view
    // rays from the centre meet the wall at normal incidence.
    b.sphere({0, 0, 0}, 1.0f, wall, 128, true);
    const auto scene = b.load();
    pm::PhotonSettings ps;
    ps.global_photons = 100'000;
    const auto maps = pm::PhotonMaps::build(*scene, ps);
    pm::RenderSettings rs;
    rs.width = rs.height = 16;
    rs.spp = 16;
    rs.gather_rays = 8;
    const pm::Frame f = pm::render(*scene, *maps, pm::Camera::look_at({0, 0, 0}, {0, 0, -1}, {0, 1, 0}, 0.6f), rs);
    EXPECT_TRUE(pm::all_finite_non_negative(f.layer(pm::Layer::combined)));
    return pm::mean_rgb(f.layer(pm::Layer::combined));
}

} // namespace

TEST(MixedFurnace, LambertPlusMirrorMatchesTheOneDimensionalIntegral) {
    const glm::dvec3 got = centre_radiance(0.0f);
    for (int c = 0; c < 3; ++c) {
        const double want = mirror_answer(kColor[c]);
        std::printf("channel %d: rendered %.4f, closed form %.4f (%+.2f %%)\n", c, got[c], want,
                    100.0 * (got[c] / want - 1.0));
        EXPECT_NEAR(got[c] / want, 1.0, 0.02) << "channel " << c << ": " << got[c] << " vs " << want;
    }
}

TEST(MixedFurnace, RoughVariantsAreBoundedAndConvergeToTheMirror) {
    double previous_error = INFINITY;
    for (const float roughness : {0.4f, 0.2f, 0.05f}) {
        SCOPED_TRACE("roughness " + std::to_string(roughness));
        const glm::dvec3 got = centre_radiance(roughness);
        double error = 0.0;
        for (int c = 0; c < 3; ++c) {
            const double d = (1.0 - kMetallic) * kColor[c];
            EXPECT_GT(got[c], kLe / (1.0 - d)) << "channel " << c << ": below the diffuse walk alone";
            EXPECT_LT(got[c], kLe / (1.0 - (d + kMetallic))) << "channel " << c << ": more than energy allows";
            error = std::max(error, std::abs(got[c] / mirror_answer(kColor[c]) - 1.0));
        }
        std::printf("roughness %.2f: rendered %.4f %.4f %.4f, largest deviation from the mirror %.2f %%\n",
                    roughness, got.x, got.y, got.z, 100.0 * error);
        // Converging: closer to the mirror as the lobe narrows (1 % slack for noise).
        EXPECT_LT(error, previous_error + 0.01);
        previous_error = error;
    }
    EXPECT_LT(previous_error, 0.03) << "roughness 0.05 is within 3 % of the mirror";
}
