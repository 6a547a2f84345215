// Same scene, settings and seed give the same image whatever the thread count.
#include <photonmap/photonmap.hpp>

#include <gtest/gtest.h>

namespace {

pm::Frame render_with(const pm::Scene& scene, int threads, std::uint64_t seed) {
    pm::PhotonSettings ps;
    ps.global_photons = 30'000;
    ps.caustic_photons = 100'000;
    ps.seed = seed;
    const auto maps = pm::PhotonMaps::build(scene, ps, {{}, nullptr, {threads}});
    pm::RenderSettings rs;
    rs.width = rs.height = 48;
    rs.spp = 4;
    rs.seed = seed;
    return pm::render(scene, *maps, scene.camera(0), rs, {{}, nullptr, {threads}});
}

} // namespace

TEST(Determinism, ImagesAreBitIdenticalAcrossThreadCounts) {
    const auto scene = pm::Scene::load(PHOTONMAP_SCENES_DIR "/cornell-glass/cornell-glass.gltf");
    const pm::Frame a = render_with(*scene, 1, 7);
    const pm::Frame b = render_with(*scene, 2, 7);
    const pm::Frame c = render_with(*scene, 3, 7);
    for (pm::Layer l : pm::kAllLayers) {
        ASSERT_EQ(a.has(l), b.has(l));
        if (!a.has(l)) continue;
        EXPECT_EQ(a.layer(l).rgb, b.layer(l).rgb) << pm::to_string(l);
        EXPECT_EQ(a.layer(l).rgb, c.layer(l).rgb) << pm::to_string(l);
    }
}

TEST(Determinism, DifferentSeedsGiveDifferentNoise) {
    const auto scene = pm::Scene::load(PHOTONMAP_SCENES_DIR "/cornell-glass/cornell-glass.gltf");
    const pm::Frame a = render_with(*scene, 2, 7);
    const pm::Frame b = render_with(*scene, 2, 8);
    EXPECT_NE(a.layer(pm::Layer::combined).rgb, b.layer(pm::Layer::combined).rgb);
}
