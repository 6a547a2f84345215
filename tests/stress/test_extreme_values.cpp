// Case 9, extreme values: a very bright tiny light (1e6 W) and a very dim one
// (1e-6 W), albedo exactly 1 and exactly 0, d + s + t = 1 exactly and inputs
// slightly above 1 (clamped with a warning or refused, never an energy gain).
#include "stress_support.hpp"

#include "gltf/material_mapping.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace {

// A room lit by a 3 cm square emitter of power `watts` (radiance P / (pi A))
// and a point light of the same power.
std::shared_ptr<const pm::Scene> room_with_power(double watts) {
    pm::test::GltfBuilder b;
    b.box({-1, -1, -1}, {1, 1, 1}, b.diffuse(glm::vec3(0.6f)), true);
    b.sphere({0.3f, -0.6f, -0.2f}, 0.3f, b.glass(1.5f), 16);
    const float h = 0.015f, area = 4 * h * h;
    const float radiance = float(watts / (M_PI * area));
    b.quad({-h, 0.99f, -h}, {h, 0.99f, -h}, {h, 0.99f, h}, {-h, 0.99f, h}, b.emissive(glm::vec3(radiance)));
    b.point_light({-0.4f, 0.5f, 0.3f}, glm::vec3(1.0f), float(watts / (4 * M_PI)));
    b.camera({0.0f, 0.0f, 0.95f}, pm::test::look_rotation(glm::normalize(glm::vec3(0, 0.3f, -1))), 1.2f);
    return b.load();
}

pm::Frame render_power(double watts) {
    const auto scene = room_with_power(watts);
    pm::PhotonSettings ps;
    ps.global_photons = 20'000;
    ps.caustic_photons = 50'000;
    const auto maps = pm::PhotonMaps::build(*scene, ps);
    EXPECT_TRUE(pm::stress::photons_ok(*maps));
    // Uniform sampling: the adaptive pass refines where the error exceeds an
    // absolute radiance (a display-referred threshold), so its sample counts,
    // unlike the transport, are not linear in the light's power.
    pm::RenderSettings rs = pm::stress::small_render(16, 2, 4);
    rs.max_spp = rs.spp;
    return pm::render(*scene, *maps, scene->camera(0), rs);
}

// A closed box of one material with a point light of power 4 pi inside.
std::shared_ptr<const pm::PhotonMaps> closed_box(pm::test::GltfBuilder& b, int material, int max_depth,
                                                 std::shared_ptr<const pm::Scene>* scene_out = nullptr) {
    b.box({-1, -1, -1}, {1, 1, 1}, material, true);
    b.point_light({0.1f, 0.2f, -0.3f}, glm::vec3(1.0f), 1.0f);
    b.camera({0.0f, 0.0f, 0.5f}, {0, 0, 0, 1}, 1.0f);
    auto scene = b.load();
    pm::PhotonSettings ps;
    ps.global_photons = 10'000;
    ps.caustic_photons = 10'000;
    ps.max_depth = max_depth;
    auto maps = pm::PhotonMaps::build(*scene, ps);
    if (scene_out) *scene_out = scene;
    return maps;
}

} // namespace

TEST(ExtremeValues, BrightAndDimLightsScaleTheImageLinearly) {
    // Same seeds, every step linear in power: the images must be exact multiples.
    const pm::Frame unit = render_power(1.0);
    ASSERT_TRUE(pm::stress::frame_ok(unit));
    ASSERT_GT(pm::stress::mean(unit.layer(pm::Layer::combined)), 0.0);
    for (double watts : {1e6, 1e-6}) {
        SCOPED_TRACE("power " + std::to_string(watts));
        const pm::Frame f = render_power(watts);
        ASSERT_TRUE(pm::stress::frame_ok(f));
        for (pm::Layer l : pm::kAllLayers) {
            ASSERT_EQ(f.has(l), unit.has(l));
            if (!f.has(l)) continue;
            const pm::Image& a = f.layer(l);
            const pm::Image& u = unit.layer(l);
            const double scale = pm::stress::mean(u) + 1e-30;
            for (std::size_t i = 0; i < a.rgb.size(); ++i)
                ASSERT_NEAR(a.rgb[i] / watts, u.rgb[i], 1e-4 * (u.rgb[i] + scale)) << pm::to_string(l) << " value " << i;
        }
    }
}

TEST(ExtremeValues, AlbedoExactlyOneStoresEveryBounceUpToMaxDepth) {
    // A lossless closed box: Russian roulette never absorbs, every photon hits
    // a wall max_depth times with its full share; radiance would be infinite,
    // the maps are bounded by max_depth and exact.
    for (int max_depth : {1, 16, 64}) {
        SCOPED_TRACE("max_depth " + std::to_string(max_depth));
        pm::test::GltfBuilder b;
        std::shared_ptr<const pm::Scene> scene;
        const auto maps = closed_box(b, b.diffuse(glm::vec3(1.0f)), max_depth, &scene);
        ASSERT_TRUE(pm::stress::photons_ok(*maps));
        EXPECT_EQ(maps->stats().global_stored, std::size_t(10'000) * std::size_t(max_depth));
        const double phi = 4.0 * M_PI;
        EXPECT_NEAR(pm::stress::stored_power(maps->data().global).x / (phi * max_depth), 1.0, 1e-5);
        const pm::Frame f = pm::render(*scene, *maps, scene->camera(0), pm::stress::small_render(8, 1, 4));
        ASSERT_TRUE(pm::stress::frame_ok(f));
    }
}

TEST(ExtremeValues, AlbedoExactlyZeroAbsorbsEverything) {
    pm::test::GltfBuilder b;
    std::shared_ptr<const pm::Scene> scene;
    const auto maps = closed_box(b, b.diffuse(glm::vec3(0.0f)), 16, &scene);
    EXPECT_EQ(maps->stats().global_stored, 0u);
    const pm::Frame f = pm::render(*scene, *maps, scene->camera(0), pm::stress::small_render(8, 1, 4));
    ASSERT_TRUE(pm::stress::frame_ok(f));
    EXPECT_EQ(pm::stress::max_value(f.layer(pm::Layer::combined)), 0.0);
}

TEST(ExtremeValues, DiffusePlusSpecularExactlyOneNeverGains) {
    // metallic 0.5 over a white base, smooth: d + s = 1 exactly (a perfect
    // mirror half). In a closed box no photon is absorbed; every hit stores,
    // so the stored power is Phi x max_depth (in expectation: the glTF base's
    // reciprocal scaling makes one diffuse bounce carry (1 - A(mu_i)) / (1 - A_avg)
    // of the power, at most (1 - F0) / (1 - F0 - (1 - F0) / 21) = 1.05 here,
    // so a photon's power is bounded by 1.05^depth, not by its start). A stored
    // photon also carries that factor for its own arrival (so that estimates
    // read the lobe), whose mean over a uniform field's arrivals is 1: the
    // box's field is uniform to within what the light's first bounces leave,
    // +0.3 % here, so the stored power is held to 1 %.
    pm::test::GltfBuilder b;
    const int m = b.raw_material({{"pbrMetallicRoughness",
                                   {{"baseColorFactor", {1, 1, 1, 1}}, {"metallicFactor", 0.5}, {"roughnessFactor", 0.0}}},
                                  {"doubleSided", true}});
    std::shared_ptr<const pm::Scene> scene;
    const auto maps = closed_box(b, m, 20, &scene);
    const pm::Material& mat = scene->materials()[0];
    for (int c = 0; c < 3; ++c) EXPECT_LE(mat.nominal.d[c] + mat.nominal.s[c] + mat.nominal.t[c], 1.0f);
    EXPECT_NEAR(mat.nominal.d.x + mat.nominal.s.x, 1.0f, 1e-6f);
    ASSERT_TRUE(pm::stress::photons_ok(*maps));
    const double phi = 4.0 * M_PI;
    const double stored = pm::stress::stored_power(maps->data().global).x;
    EXPECT_LE(stored, phi * 20 * (1.0 + 1e-2));
    EXPECT_GE(stored, phi * 20 * 0.99);
    const double per_bounce = 0.96 / (1.0 - (0.04 + 0.96 / 21.0));
    EXPECT_LE(pm::stress::max_photon_power(maps->data().global), float(phi / 10'000.0 * std::pow(per_bounce, 20)));
    const pm::Frame f = pm::render(*scene, *maps, scene->camera(0), pm::stress::small_render(8, 1, 4));
    ASSERT_TRUE(pm::stress::frame_ok(f));
}

TEST(ExtremeValues, MappedMaterialsNeverExceedOne) {
    // Every combination of the glTF factors, in range, at 1 exactly and just
    // beyond it: d + s + t <= 1 per channel, all >= 0, out-of-range clamped
    // with a warning that names the factor.
    const float values[] = {0.0f, 0.3f, 1.0f, 1.0000001f, 1.001f, -1e-7f};
    int combinations = 0;
    for (float color : values)
        for (float metallic : values)
            for (float transmission : values)
                for (float spec_color : {0.0f, 1.0f, 1.5f, 1e30f})
                    for (float ior : {1.0f, 1.5f, 3.0f, 10.0f, 11.0f}) {
                        pm::detail::GltfMaterialInput in;
                        in.base_color = glm::vec3(color, 1.0f, 0.5f);
                        in.metallic = metallic;
                        in.transmission = transmission;
                        in.specular_color = glm::vec3(spec_color);
                        in.ior = ior;
                        in.roughness = 0.0f;
                        std::vector<std::string> warnings;
                        const pm::Material m = pm::detail::map_gltf_material(in, "material 0", warnings);
                        for (int c = 0; c < 3; ++c) {
                            const float sum = m.nominal.d[c] + m.nominal.s[c] + m.nominal.t[c];
                            ASSERT_LE(sum, 1.0f) << "color " << color << " metallic " << metallic << " t "
                                                 << transmission << " spec " << spec_color << " ior " << ior;
                            ASSERT_GE(std::min({m.nominal.d[c], m.nominal.s[c], m.nominal.t[c]}), 0.0f);
                        }
                        const bool out_of_range = color > 1.0f || color < 0.0f || metallic > 1.0f ||
                                                  metallic < 0.0f || transmission > 1.0f || transmission < 0.0f ||
                                                  spec_color > 1.0f || ior > 10.0f;
                        EXPECT_EQ(!warnings.empty(), out_of_range) << "color " << color << " metallic " << metallic
                                                                   << " t " << transmission << " spec " << spec_color;
                        ++combinations;
                    }
    EXPECT_EQ(combinations, 6 * 6 * 6 * 4 * 5);
}

TEST(ExtremeValues, FactorsAboveOneInAFileAreClampedOrRefused) {
    // glTF's schema caps baseColorFactor at 1: a file with 1.001 is refused,
    // naming the factor. specularColorFactor has no cap in the schema: 1.5 is
    // clamped with a warning. Either way no material reflects more than 1.
    {
        pm::test::GltfBuilder b;
        const int m = b.raw_material({{"pbrMetallicRoughness", {{"baseColorFactor", {1.001, 1, 1, 1}}}}});
        b.box({-1, -1, -1}, {1, 1, 1}, m, true);
        try {
            b.load();
            ADD_FAILURE() << "baseColorFactor 1.001 was accepted";
        } catch (const pm::SceneError& e) {
            EXPECT_NE(std::string(e.what()).find("baseColorFactor"), std::string::npos) << e.what();
        }
    }
    pm::test::GltfBuilder b;
    const int m = b.raw_material(
        {{"pbrMetallicRoughness", {{"baseColorFactor", {1, 1, 1, 1}}, {"metallicFactor", 0.0}, {"roughnessFactor", 0.0}}},
         {"extensions", {{"KHR_materials_specular", {{"specularColorFactor", {1.5, 1.5, 1.5}}, {"specularFactor", 1.0}}},
                         {"KHR_materials_ior", {{"ior", 3.0}}}}}});
    std::shared_ptr<const pm::Scene> scene;
    const auto maps = closed_box(b, m, 20, &scene);
    bool warned = false;
    for (const auto& w : scene->warnings()) warned |= w.find("specularColorFactor") != std::string::npos;
    EXPECT_TRUE(warned);
    const pm::Material& mat = scene->materials()[0];
    for (int c = 0; c < 3; ++c) EXPECT_LE(mat.nominal.d[c] + mat.nominal.s[c] + mat.nominal.t[c], 1.0f);
    const double phi = 4.0 * M_PI;
    // Stored photons carry the diffuse lobe's arrival factor, 1 on average over
    // a uniform field (see DiffusePlusSpecularExactlyOneNeverGains): 1 %.
    EXPECT_LE(pm::stress::stored_power(maps->data().global).x, phi * 20 * (1.0 + 1e-2));
    // F0 = 0.25 (ior 3): one diffuse bounce carries at most 0.75 / (1 - 0.25 - 0.75 / 21) of the power.
    const double per_bounce = 0.75 / (1.0 - (0.25 + 0.75 / 21.0));
    EXPECT_LE(pm::stress::max_photon_power(maps->data().global), float(phi / 10'000.0 * std::pow(per_bounce, 20)));
}
