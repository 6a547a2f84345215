// A frame's estimate of its own error (Frame::error) and the stopping rules.
// The noise part must match what a second render seed shows (the RMS
// difference of two seeds over sqrt 2), and be the same whatever the
// thread count; the rules must stop where they say.
#include <photonmap/photonmap.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace {

struct Fixture {
    std::shared_ptr<const pm::Scene> scene;
    std::shared_ptr<const pm::PhotonMaps> maps;
    pm::RenderSettings render;
};

Fixture glass(const char* quality = "preview", int size = 96) {
    Fixture f;
    f.scene = pm::Scene::load(PHOTONMAP_SCENES_DIR "/cornell-glass/cornell-glass.gltf");
    pm::PhotonSettings ps;
    pm::apply_quality(quality, ps, f.render);
    ps.global_photons = 30'000;
    ps.caustic_photons = 150'000;
    f.maps = pm::PhotonMaps::build(*f.scene, ps);
    f.render.width = f.render.height = size;
    return f;
}

pm::RenderOptions no_view() {
    pm::RenderOptions o;
    o.photons_view = false;
    return o;
}

TEST(FrameError, TheNoiseTermMatchesTheDifferenceOfTwoRenderSeeds) {
    for (const char* q : {"preview", "final"}) {
        const Fixture f = glass(q, 128);
        const pm::Frame a = pm::render(*f.scene, *f.maps, f.scene->camera(0), f.render, no_view());
        pm::RenderSettings other = f.render;
        other.seed = 77;
        const pm::Frame b = pm::render(*f.scene, *f.maps, f.scene->camera(0), other, no_view());
        const double between = pm::rmse(a.layer(pm::Layer::combined), b.layer(pm::Layer::combined)) / std::sqrt(2.0);
        const double mean_estimate = 0.5 * (a.error.noise + b.error.noise);
        EXPECT_GT(mean_estimate, 0.75 * between) << q;
        EXPECT_LT(mean_estimate, 1.33 * between) << q;
        EXPECT_GT(a.error.photon_map, 0.0) << q;
        EXPECT_NEAR(a.error.rmse, std::hypot(a.error.noise, a.error.photon_map), 1e-12);
        EXPECT_GT(a.error.probe_pixels, 0u);
        EXPECT_EQ(a.stopped_by, pm::StopRule::samples);
        EXPECT_EQ(a.rounds, 1);
    }
}

TEST(FrameError, IsTheSameWhateverTheThreadCount) {
    const Fixture f = glass("default", 64);
    pm::RenderOptions one = no_view(), two = no_view();
    one.threads.threads = 1;
    two.threads.threads = 2;
    const pm::Frame a = pm::render(*f.scene, *f.maps, f.scene->camera(0), f.render, one);
    const pm::Frame b = pm::render(*f.scene, *f.maps, f.scene->camera(0), f.render, two);
    EXPECT_EQ(a.error.noise, b.error.noise);
    EXPECT_EQ(a.error.photon_map, b.error.photon_map);
    EXPECT_EQ(a.error.probe_pixels, b.error.probe_pixels);
    EXPECT_EQ(a.layer(pm::Layer::combined).rgb, b.layer(pm::Layer::combined).rgb);
}

TEST(FrameError, MorePhotonsShrinkTheMapsShare) {
    Fixture f = glass("preview", 48);
    pm::PhotonSettings more;
    more.global_photons = 300'000;
    more.caustic_photons = 1'500'000;
    const auto maps = pm::PhotonMaps::build(*f.scene, more);
    const pm::Frame a = pm::render(*f.scene, *f.maps, f.scene->camera(0), f.render, no_view());
    const pm::Frame b = pm::render(*f.scene, *maps, f.scene->camera(0), f.render, no_view());
    EXPECT_LT(b.error.photon_map, a.error.photon_map);
}

TEST(StoppingRules, TargetErrorAddsRoundsUntilTheEstimateReachesIt) {
    const Fixture f = glass("preview", 48);
    const pm::Frame plain = pm::render(*f.scene, *f.maps, f.scene->camera(0), f.render, no_view());
    pm::RenderOptions o = no_view();
    o.target_error = std::max(plain.error.photon_map * 1.5, 0.6 * plain.error.rmse);
    const pm::Frame ruled = pm::render(*f.scene, *f.maps, f.scene->camera(0), f.render, o);
    EXPECT_EQ(ruled.stopped_by, pm::StopRule::target_error);
    EXPECT_LE(ruled.error.rmse, o.target_error);
    EXPECT_GT(ruled.rounds, 1);
    EXPECT_GT(ruled.mean_spp, plain.mean_spp);
    // The same rounds give the same image.
    const pm::Frame again = pm::render(*f.scene, *f.maps, f.scene->camera(0), f.render, o);
    EXPECT_EQ(again.rounds, ruled.rounds);
    EXPECT_EQ(again.layer(pm::Layer::combined).rgb, ruled.layer(pm::Layer::combined).rgb);
    // A target under the maps' share cannot be reached by samples: said so at once.
    pm::RenderOptions floor = no_view();
    floor.target_error = 0.5 * plain.error.photon_map;
    const pm::Frame f2 = pm::render(*f.scene, *f.maps, f.scene->camera(0), f.render, floor);
    EXPECT_EQ(f2.stopped_by, pm::StopRule::error_floor);
    EXPECT_EQ(f2.rounds, 1);
}

TEST(StoppingRules, ATimeBudgetStopsBeforeARoundWouldPassIt) {
    const Fixture f = glass("preview", 48);
    pm::RenderOptions o = no_view();
    o.time_budget = 1e-6; // past already: no round is added
    const pm::Frame a = pm::render(*f.scene, *f.maps, f.scene->camera(0), f.render, o);
    EXPECT_EQ(a.stopped_by, pm::StopRule::time_budget);
    EXPECT_EQ(a.rounds, 1);
    pm::RenderOptions capped = no_view();
    capped.target_error = 1e-9;
    capped.max_rounds = 3;
    const pm::Frame b = pm::render(*f.scene, *f.maps, f.scene->camera(0), f.render, capped);
    EXPECT_TRUE(b.stopped_by == pm::StopRule::round_limit || b.stopped_by == pm::StopRule::error_floor);
}

} // namespace
