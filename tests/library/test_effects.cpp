// Only the effects a scene calls for are simulated, and the choice is reported.
#include "../support/gltf_builder.hpp"

#include <photonmap/photonmap.hpp>

#include <gtest/gtest.h>

#include <algorithm>

namespace {

pm::PhotonSettings small_settings() {
    pm::PhotonSettings ps;
    ps.global_photons = 30'000;
    ps.caustic_photons = 100'000;
    return ps;
}

pm::RenderSettings small_frame() {
    pm::RenderSettings rs;
    rs.width = rs.height = 40;
    rs.spp = 4;
    return rs;
}

} // namespace

TEST(Effects, DiffuseOnlyBoxBuildsNoCausticMapAndRendersTheSame) {
    const auto scene = pm::Scene::load(PHOTONMAP_SCENES_DIR "/cornell-empty/cornell-empty.gltf");
    const pm::Effects& fx = scene->effects();
    EXPECT_FALSE(fx.caustics.enabled);
    EXPECT_NE(fx.caustics.reason.find("no specular"), std::string::npos) << fx.caustics.reason;
    EXPECT_FALSE(fx.refraction.enabled);
    EXPECT_FALSE(fx.glossy.enabled);
    EXPECT_TRUE(fx.emission.enabled);

    const auto automatic = pm::PhotonMaps::build(*scene, small_settings());
    EXPECT_FALSE(automatic->stats().caustic_built);
    EXPECT_EQ(automatic->stats().caustic_emitted, 0u);
    EXPECT_EQ(automatic->stats().caustic_stored, 0u);
    EXPECT_EQ(automatic->stats().kd_trees_built, 2u); // global photons + irradiance points

    pm::PhotonSettings forced = small_settings();
    forced.caustics = pm::Toggle::on;
    const auto with_caustics = pm::PhotonMaps::build(*scene, forced);
    EXPECT_TRUE(with_caustics->stats().caustic_built);
    EXPECT_EQ(with_caustics->stats().caustic_emitted, forced.caustic_photons);
    EXPECT_EQ(with_caustics->stats().caustic_stored, 0u) << "no specular surface: no L S+ D path exists";

    const pm::Frame a = pm::render(*scene, *automatic, scene->camera(0), small_frame());
    const pm::Frame b = pm::render(*scene, *with_caustics, scene->camera(0), small_frame());
    EXPECT_FALSE(a.has(pm::Layer::caustic));
    EXPECT_FALSE(a.has(pm::Layer::specular));
    EXPECT_EQ(a.layer(pm::Layer::combined).rgb, b.layer(pm::Layer::combined).rgb);
}

TEST(Effects, GlassSceneBuildsACausticMap) {
    const auto scene = pm::Scene::load(PHOTONMAP_SCENES_DIR "/cornell-glass/cornell-glass.gltf");
    EXPECT_TRUE(scene->effects().caustics.enabled);
    EXPECT_TRUE(scene->effects().refraction.enabled);
    const auto maps = pm::PhotonMaps::build(*scene, small_settings());
    EXPECT_TRUE(maps->stats().caustic_built);
    EXPECT_GT(maps->stats().caustic_stored, 1000u);
    const pm::Frame f = pm::render(*scene, *maps, scene->camera(0), small_frame());
    EXPECT_TRUE(f.has(pm::Layer::caustic));
    EXPECT_TRUE(f.has(pm::Layer::specular));
}

TEST(Effects, CausticsForcedOffAreAbsent) {
    const auto scene = pm::Scene::load(PHOTONMAP_SCENES_DIR "/cornell-glass/cornell-glass.gltf");
    pm::PhotonSettings ps = small_settings();
    ps.caustics = pm::Toggle::off;
    const auto maps = pm::PhotonMaps::build(*scene, ps);
    EXPECT_FALSE(maps->stats().caustic_built);
    EXPECT_EQ(maps->stats().caustic_reason, "forced off by settings");
    EXPECT_FALSE(pm::render(*scene, *maps, scene->camera(0), small_frame()).has(pm::Layer::caustic));
}

TEST(Effects, LightFacingAwayBuildsNothingAndRendersBlack) {
    pm::test::GltfBuilder b;
    b.box({-1, -1, -1}, {1, 1, 1}, b.diffuse(glm::vec3(0.7f)), true);
    b.sphere({0.3f, -0.6f, 0.0f}, 0.3f, b.glass(1.5f));
    // A spot light outside the box, pointing away from it.
    b.spot_light({0, 3, 0}, pm::test::look_rotation({0, 1, 0}), 100.0f, 0.2f, 0.4f);
    b.camera({0, 0, 0.9f}, {0, 0, 0, 1}, 1.0f);
    const auto scene = b.load();
    EXPECT_FALSE(scene->effects().light_reaches_scene.enabled);
    EXPECT_FALSE(scene->effects().caustics.enabled);
    EXPECT_FALSE(scene->effects().diffuse.enabled);
    const auto maps = pm::PhotonMaps::build(*scene, small_settings());
    EXPECT_FALSE(maps->stats().global_built);
    EXPECT_FALSE(maps->stats().caustic_built);
    EXPECT_EQ(maps->stats().global_emitted + maps->stats().caustic_emitted, 0u);
    EXPECT_EQ(maps->stats().kd_trees_built, 0u);
    ASSERT_FALSE(maps->stats().warnings.empty());
    EXPECT_NE(maps->stats().warnings[0].find("no light reaches"), std::string::npos);
    const pm::Frame f = pm::render(*scene, *maps, scene->camera(0), small_frame());
    const auto& rgb = f.layer(pm::Layer::combined).rgb;
    EXPECT_TRUE(std::all_of(rgb.begin(), rgb.end(), [](float v) { return v == 0.0f; }));
}

TEST(Effects, MirrorOnlyRoomBuildsNoGlobalMap) {
    pm::test::GltfBuilder b;
    b.box({-1, -1, -1}, {1, 1, 1}, b.mirror(glm::vec3(0.9f)), true);
    b.point_light({0, 0.5f, 0}, glm::vec3(1.0f), 10.0f);
    b.camera({0, 0, 0.9f}, {0, 0, 0, 1}, 1.0f);
    const auto scene = b.load();
    EXPECT_FALSE(scene->effects().diffuse.enabled);
    EXPECT_EQ(scene->effects().diffuse.reason, "no diffuse surface");
    // Mirrors lit directly, but nothing diffuse to hold a caustic photon.
    EXPECT_FALSE(scene->effects().caustics.enabled);
    EXPECT_EQ(scene->effects().caustics.reason, "no diffuse surface to receive caustics");
    const auto maps = pm::PhotonMaps::build(*scene, small_settings());
    EXPECT_FALSE(maps->stats().global_built);
    EXPECT_EQ(maps->stats().global_emitted, 0u);
    EXPECT_FALSE(maps->stats().caustic_built);
    EXPECT_EQ(maps->stats().caustic_emitted, 0u);
    const pm::Frame f = pm::render(*scene, *maps, scene->camera(0), small_frame());
    EXPECT_FALSE(f.has(pm::Layer::indirect));
    EXPECT_FALSE(f.has(pm::Layer::photons));
    EXPECT_TRUE(f.has(pm::Layer::specular));
    EXPECT_TRUE(pm::all_finite_non_negative(f.layer(pm::Layer::combined)));
}

TEST(Effects, GlossyAndLightTypesAreReported) {
    pm::test::GltfBuilder b;
    b.quad({-1, 0, -1}, {-1, 0, 1}, {1, 0, 1}, {1, 0, -1}, b.mirror(glm::vec3(0.8f), 0.4f));
    b.directional_light(pm::test::look_rotation({0, -1, 0}), 3.0f);
    b.point_light({0, 1, 0}, glm::vec3(1.0f), 1.0f);
    const auto scene = b.load();
    const pm::Effects& fx = scene->effects();
    EXPECT_TRUE(fx.glossy.enabled);
    EXPECT_TRUE(fx.directional_lights);
    EXPECT_TRUE(fx.point_lights);
    EXPECT_FALSE(fx.spot_lights);
    EXPECT_FALSE(fx.area_lights);
    EXPECT_FALSE(fx.emission.enabled);
}

TEST(EffectTable, RowsAreDistinctAndDescribed) {
    for (std::size_t i = 0; i < pm::kEffectCount; ++i) {
        const pm::EffectInfo& e = pm::kEffects[i];
        EXPECT_FALSE(e.description.empty()) << e.name;
        EXPECT_FALSE(e.work.empty()) << e.name;
        for (std::size_t j = 0; j < i; ++j) {
            EXPECT_NE(e.name, pm::kEffects[j].name);
            EXPECT_NE(e.decision, pm::kEffects[j].decision) << e.name << " and " << pm::kEffects[j].name;
        }
    }
}

// The table's `layers` are what the render plan gives: every planned layer
// but combined is one an enabled effect of the scene names.
TEST(EffectTable, EveryPlannedLayerComesFromAnEnabledEffect) {
    for (const char* name : {"cornell-empty", "cornell-glass", "cornell-glossy", "spot-glossy"}) {
        const std::string path = std::string(PHOTONMAP_SCENES_DIR) + "/" + name + "/" + name + ".gltf";
        const auto scene = pm::Scene::load(path);
        const auto maps = pm::PhotonMaps::build(*scene, small_settings());
        pm::RenderOptions all;
        all.photons_view = true;
        for (const pm::Layer l : pm::planned_layers(*scene, *maps, all)) {
            if (l == pm::Layer::combined) continue;
            const bool named = std::any_of(pm::kEffects.begin(), pm::kEffects.end(), [&](const pm::EffectInfo& e) {
                return pm::enables(e, l) && (scene->effects().*e.decision).enabled;
            });
            EXPECT_TRUE(named) << name << ": layer " << pm::to_string(l) << " is planned, no enabled effect names it";
        }
    }
}
