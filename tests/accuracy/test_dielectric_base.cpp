// The diffuse lobe of the glTF dielectric base in every estimate. A smooth
// plane of the default dielectric (metallic 0, roughness 0, specularFactor 1,
// ior 1.5, so F0 = ((1.5 - 1) / (1.5 + 1))^2 = 0.04) and base colour 0.5,
// seen at normal incidence (mu_o = 1) under a sun at theta from the normal
// (mu_i = cos theta) of irradiance E across its beam. The README's diffuse
// lobe, with the layer's directional albedo A(mu) = F0 + (1 - F0)(1 - mu)^5 and
// its cosine-weighted mean A_avg = 2 int A(mu) mu dmu = F0 + (1 - F0) / 21:
//   L = rho / pi (1 - A(mu_o)) (1 - A(mu_i)) / (1 - A_avg) E mu_i.
// The factor (1 - A(mu_i)) / (1 - A_avg) is 1.050 / 0.920 / 0.646 at
// 0 / 70 / 80 degrees. Every estimate must give it: the shadow ray (direct
// layer), the photon map (photons layer: the precomputed irradiance at the
// nearest global photon through the gather's d/s/t roulette) and the
// environment's next-event estimate of the same sun given as an image.
// Before, the photon terms read the albedo / pi alone (1.000 / 1.002 / 1.007
// of the albedo form against the BRDF's 1.050 / 0.921 / 0.645), and the
// image sun's direct term read +55 % at 80 degrees.
#include "../support/gltf_builder.hpp"
#include "../support/hdr_images.hpp"

#include <photonmap/photonmap.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace {

constexpr double kRho = 0.5;
constexpr double kF0 = 0.04;
constexpr float kSun = 2.0f; // irradiance across the beam, W/m^2

double layer_albedo(double mu) { return kF0 + (1.0 - kF0) * std::pow(1.0 - mu, 5.0); }

double closed_form(double theta) {
    const double mu = std::cos(theta), a_avg = kF0 + (1.0 - kF0) / 21.0;
    return kRho / M_PI * (1.0 - layer_albedo(1.0)) * (1.0 - layer_albedo(mu)) / (1.0 - a_avg) * kSun * mu;
}

// The plane y = 0, [-3, 3]^2, and an orthographic camera straight above it
// seeing its central 2 x 2 m (the global radius, 0.06 of the diagonal, keeps
// every estimate there 0.5 m from the edges). The sun, when given, travels
// in the x-y plane at theta from the downward normal.
pm::test::GltfBuilder plastic_plane() {
    pm::test::GltfBuilder b;
    const int plastic = b.raw_material(
        {{"pbrMetallicRoughness",
          {{"baseColorFactor", {kRho, kRho, kRho, 1.0}}, {"metallicFactor", 0.0}, {"roughnessFactor", 0.0}}}});
    const float s = 3.0f;
    b.quad({-s, 0, -s}, {-s, 0, s}, {s, 0, s}, {s, 0, -s}, plastic);
    b.ortho_camera({0, 2, 0}, pm::test::look_rotation({0, -1, 0}), 1.0f);
    return b;
}

glm::vec3 sun_travel(double theta) { return {float(std::sin(theta)), -float(std::cos(theta)), 0.0f}; }

struct Layers {
    double direct, photons;
};

Layers render_plane(const pm::Scene& scene) {
    pm::PhotonSettings ps;
    ps.global_photons = 2'000'000;
    ps.caustics = pm::Toggle::off;
    const auto maps = pm::PhotonMaps::build(scene, ps);
    pm::RenderSettings rs;
    rs.width = rs.height = 32;
    rs.spp = rs.max_spp = 4;
    rs.gather_rays = 1;
    rs.area_samples = 4;
    const pm::Frame f = pm::render(scene, *maps, scene.camera(0), rs);
    EXPECT_TRUE(f.has(pm::Layer::direct));
    EXPECT_TRUE(f.has(pm::Layer::photons));
    EXPECT_EQ(f.non_finite_samples, 0u);
    return {pm::mean_rgb(f.layer(pm::Layer::direct)).y, pm::mean_rgb(f.layer(pm::Layer::photons)).y};
}

} // namespace

TEST(DielectricBase, PhotonTermsFollowTheDiffuseLobeAtEveryAngle) {
    for (const double degrees : {0.0, 70.0, 80.0}) {
        SCOPED_TRACE("sun at " + std::to_string(int(degrees)) + " degrees");
        const double theta = degrees * M_PI / 180.0;
        pm::test::GltfBuilder b = plastic_plane();
        b.directional_light(pm::test::look_rotation(sun_travel(theta)), kSun);
        const auto scene = b.load();
        const Layers got = render_plane(*scene);
        const double want = closed_form(theta);
        std::printf("%2.0f deg: closed form %.5f, direct %.5f (%.4f), photons %.5f (%.4f)\n", degrees, want,
                    got.direct, got.direct / want, got.photons, got.photons / want);
        EXPECT_NEAR(got.direct / want, 1.0, 0.02) << "direct layer";
        EXPECT_NEAR(got.photons / want, 1.0, 0.02) << "photons layer";
    }
}

// The 80-degree sun as an equirectangular image (720 x 360, half a degree a
// pixel): 2 x 2 pixels, theta in [79.5, 80.5] degrees about +Y and phi in
// [0, 1] degree beside +X (u = 0.5 + phi / 2 pi, v = theta / pi), of radiance
// Ls. Their irradiance on the plane is Ls dphi (sin^2 theta1 - sin^2 theta0) / 2,
// set equal to the directional sun's kSun cos 80. The light arrives from +X,
// the directional sun travels towards -X: the same half-degree-wide sun on
// the same side.
TEST(DielectricBase, SunAsAnImageMatchesTheDirectionalSun) {
    constexpr int kW = 720, kH = 360;
    const double theta0 = 159.0 * M_PI / kH, theta1 = 161.0 * M_PI / kH, dphi = 2.0 * 2.0 * M_PI / kW;
    const double theta = 80.0 * M_PI / 180.0;
    const double ls = kSun * std::cos(theta) /
                      (dphi * 0.5 * (std::pow(std::sin(theta1), 2.0) - std::pow(std::sin(theta0), 2.0)));
    pm::Image sky = pm::test::patch_image(kW, kH, kW / 2, kW / 2 + 2, 159, 161, float(ls));

    // look_rotation takes the travel direction: from +X downwards is (-sin, -cos, 0).
    pm::test::GltfBuilder b = plastic_plane();
    b.directional_light(pm::test::look_rotation({-float(std::sin(theta)), -float(std::cos(theta)), 0.0f}), kSun);
    const Layers sun = render_plane(*b.load());

    pm::LoadOptions o{.allow_external_files = false, .source_name = "test scene"};
    o.environment = pm::Environment{glm::vec3(1.0f), {}, pm::test::encode_exr_image(sky)};
    const Layers image = render_plane(*plastic_plane().load(o));
    const double want = closed_form(theta);
    std::printf("80 deg sun: closed form %.5f; directional: direct %.5f photons %.5f; image: direct %.5f (%.4f of "
                "the directional) photons %.5f\n",
                want, sun.direct, sun.photons, image.direct, image.direct / sun.direct, image.photons);
    EXPECT_NEAR(image.direct / sun.direct, 1.0, 0.02) << "direct layer, image against directional sun";
    EXPECT_NEAR(image.direct / want, 1.0, 0.02) << "direct layer of the image sun";
    EXPECT_NEAR(image.photons / want, 1.0, 0.02) << "photons layer of the image sun";
}
