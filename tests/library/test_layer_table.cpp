// The layer table (photonmap/layers.hpp) drives every list of layers: names
// round-trip, and `combined` is the sum of the layers marked in_combined.
#include <photonmap/photonmap.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace {

TEST(LayerTable, NamesRoundTripAndAreTheOnesUsersScriptAgainst) {
    EXPECT_EQ(pm::layer_names(), "combined, direct, specular, caustic, indirect, emitted, photons");
    for (const pm::LayerInfo& l : pm::kLayers) {
        EXPECT_EQ(pm::layer_from_string(std::string(l.name)), l.id);
        EXPECT_EQ(pm::to_string(l.id), l.name);
        EXPECT_FALSE(l.description.empty()) << l.name;
    }
    EXPECT_EQ(pm::layer_from_string("Combined"), std::nullopt);
}

TEST(LayerTable, CombinedIsTheSumOfTheInCombinedLayers) {
    const auto scene = pm::Scene::load(PHOTONMAP_SCENES_DIR "/cornell-glass/cornell-glass.gltf");
    pm::PhotonSettings ps;
    ps.global_photons = 20'000;
    ps.caustic_photons = 50'000;
    const auto maps = pm::PhotonMaps::build(*scene, ps);
    pm::RenderSettings rs;
    rs.width = rs.height = 24;
    rs.spp = 2;
    rs.gather_rays = 2;
    const pm::Frame f = pm::render(*scene, *maps, scene->camera(), rs);
    const pm::Image& combined = f.layer(pm::Layer::combined);
    int summed = 0;
    for (const pm::LayerInfo& l : pm::kLayers) summed += l.in_combined && f.has(l.id);
    ASSERT_GE(summed, 4); // direct, specular, caustic, indirect at least in this scene
    double worst = 0.0;
    for (std::size_t i = 0; i < combined.rgb.size(); ++i) {
        double sum = 0.0;
        for (const pm::LayerInfo& l : pm::kLayers)
            if (l.in_combined && f.has(l.id)) sum += f.layer(l.id).rgb[i];
        worst = std::max(worst, std::abs(sum - combined.rgb[i]) / std::max(1.0, std::abs(sum)));
    }
    EXPECT_LT(worst, 1e-5);
    // The photons view is not part of the image.
    EXPECT_FALSE(pm::layer_info(pm::Layer::photons).in_combined);
}

} // namespace
