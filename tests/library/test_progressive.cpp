// Progressive rendering (render_progressive): the pass schedule, the
// stopping rules, determinism whatever the thread count, and that what the
// later passes switch off (precomputed irradiance, caches, the adaptive
// choice from their own samples) keeps the image's expectation.
#include <photonmap/photonmap.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

namespace {

struct Fixture {
    std::shared_ptr<const pm::Scene> scene;
    std::shared_ptr<const pm::PhotonMaps> maps;
    pm::RenderSettings render;
};

Fixture glass(int size = 48) {
    Fixture f;
    f.scene = pm::Scene::load(PHOTONMAP_SCENES_DIR "/cornell-glass/cornell-glass.gltf");
    pm::PhotonSettings ps;
    pm::apply_quality("preview", ps, f.render);
    ps.global_photons = 20'000;
    ps.caustic_photons = 100'000;
    f.maps = pm::PhotonMaps::build(*f.scene, ps);
    f.render.width = f.render.height = size;
    return f;
}

pm::ProgressiveOptions passes(int n, int threads = 0) {
    pm::ProgressiveOptions o;
    o.max_passes = n;
    o.render.photons_view = false;
    o.render.threads.threads = threads;
    return o;
}

double mean_of(const pm::Image& img) {
    const glm::dvec3 m = pm::mean_rgb(img);
    return (m.x + m.y + m.z) / 3.0;
}

TEST(Progressive, ScheduleShrinksTheDiscAsPassesAddUp) {
    pm::PhotonSettings ps;
    pm::RenderSettings rs;
    const double alpha = 2.0 / 3.0;
    const pm::PassPlan first = pm::plan_pass(1, ps, rs, alpha);
    EXPECT_EQ(first.photon_seed, ps.seed);
    EXPECT_EQ(first.sample_seed, rs.seed);
    EXPECT_DOUBLE_EQ(first.radius_scale, 1.0);
    double last = 1.0;
    for (int i : {2, 8, 64, 4096}) {
        const pm::PassPlan p = pm::plan_pass(i, ps, rs, alpha);
        // The disc's area i^(alpha - 1): r_i^2 = r_1^2 i^(-1/3).
        EXPECT_NEAR(p.radius_scale * p.radius_scale, std::pow(double(i), -1.0 / 3.0), 1e-12) << i;
        EXPECT_LT(p.radius_scale, last) << i;
        EXPECT_NE(p.photon_seed, first.photon_seed) << i;
        EXPECT_NE(p.sample_seed, first.sample_seed) << i;
        last = p.radius_scale;
    }
    EXPECT_NE(pm::plan_pass(2, ps, rs, alpha).photon_seed, pm::plan_pass(3, ps, rs, alpha).photon_seed);
    EXPECT_NE(pm::plan_pass(2, ps, rs, alpha).sample_seed, pm::plan_pass(3, ps, rs, alpha).sample_seed);
}

TEST(Progressive, StopsWhereItsRulesSay) {
    const Fixture f = glass(24);
    pm::ProgressiveOptions none = passes(0);
    EXPECT_THROW(pm::render_progressive(*f.scene, *f.maps, f.scene->camera(0), f.render, none), pm::SettingsError);
    pm::ProgressiveOptions bad_alpha = passes(2);
    bad_alpha.alpha = 1.0;
    EXPECT_THROW(pm::render_progressive(*f.scene, *f.maps, f.scene->camera(0), f.render, bad_alpha),
                 pm::SettingsError);

    int calls = 0;
    pm::ProgressiveOptions counted = passes(3);
    counted.on_pass = [&](const pm::Frame& fr, const pm::PassReport& r) {
        ++calls;
        EXPECT_EQ(fr.passes, calls);
        EXPECT_EQ(r.plan.pass, calls);
        EXPECT_GE(r.elapsed, r.pass_seconds);
        EXPECT_DOUBLE_EQ(r.error.rmse, fr.error.rmse);
        return true;
    };
    const pm::Frame three = pm::render_progressive(*f.scene, *f.maps, f.scene->camera(0), f.render, counted);
    EXPECT_EQ(three.passes, 3);
    EXPECT_EQ(calls, 3);
    EXPECT_EQ(three.stopped_by, pm::StopRule::samples);

    pm::ProgressiveOptions stop_early = passes(10);
    stop_early.on_pass = [](const pm::Frame& fr, const pm::PassReport&) { return fr.passes < 2; };
    const pm::Frame two = pm::render_progressive(*f.scene, *f.maps, f.scene->camera(0), f.render, stop_early);
    EXPECT_EQ(two.passes, 2);
    EXPECT_EQ(two.stopped_by, pm::StopRule::caller);

    pm::ProgressiveOptions reachable = passes(50);
    reachable.target_error = 1.0; // any frame's estimate is below it
    const pm::Frame one = pm::render_progressive(*f.scene, *f.maps, f.scene->camera(0), f.render, reachable);
    EXPECT_EQ(one.passes, 1);
    EXPECT_EQ(one.stopped_by, pm::StopRule::target_error);
}

TEST(Progressive, SamePassesGiveTheSameImageWhateverTheThreadCount) {
    const Fixture f = glass(40);
    const pm::Frame a = pm::render_progressive(*f.scene, *f.maps, f.scene->camera(0), f.render, passes(3, 1));
    const pm::Frame b = pm::render_progressive(*f.scene, *f.maps, f.scene->camera(0), f.render, passes(3, 2));
    ASSERT_EQ(a.passes, 3);
    for (pm::Layer l : pm::kAllLayers) {
        ASSERT_EQ(a.has(l), b.has(l));
        if (!a.has(l)) continue;
        const auto& x = a.layer(l).rgb;
        const auto& y = b.layer(l).rgb;
        ASSERT_EQ(x.size(), y.size());
        EXPECT_EQ(0, std::memcmp(x.data(), y.data(), x.size() * sizeof(float))) << pm::to_string(l);
    }
    EXPECT_DOUBLE_EQ(a.error.rmse, b.error.rmse);
    // The first pass is render() itself.
    const pm::Frame single = pm::render_progressive(*f.scene, *f.maps, f.scene->camera(0), f.render, passes(1));
    pm::RenderOptions ro;
    ro.photons_view = false;
    const pm::Frame direct = pm::render(*f.scene, *f.maps, f.scene->camera(0), f.render, ro);
    EXPECT_EQ(single.layer(pm::Layer::combined).rgb, direct.layer(pm::Layer::combined).rgb);
}

TEST(Progressive, LaterPassesKeepTheImagesExpectation) {
    // A later pass alone (no precompute, no caches, no approximate glossy,
    // a refine mask from elsewhere) against the first: the same mean to
    // within their noise, as every layer's expectation is kept.
    Fixture f = glass(64);
    pm::ProgressiveOptions o = passes(9);
    std::vector<double> later;
    double previous_sum = 0.0, first = 0.0;
    o.on_pass = [&](const pm::Frame& fr, const pm::PassReport&) {
        const double sum = mean_of(fr.layer(pm::Layer::combined)) * fr.passes;
        if (fr.passes == 1) first = sum;
        else later.push_back(sum - previous_sum);
        previous_sum = sum;
        return true;
    };
    pm::render_progressive(*f.scene, *f.maps, f.scene->camera(0), f.render, o);
    double mu = 0.0;
    for (double v : later) mu += v;
    mu /= double(later.size());
    double var = 0.0;
    for (double v : later) var += (v - mu) * (v - mu);
    const double se = std::sqrt(var / double(later.size() - 1) / double(later.size()));
    EXPECT_NEAR(mu / first, 1.0, std::max(0.01, 3.0 * se / first));
}

TEST(Progressive, NoPrecomputeEstimatesFromThePhotons) {
    const Fixture f = glass(48);
    pm::PhotonSettings ps = f.maps->settings();
    ps.irradiance_stride = 0;
    const auto direct = pm::PhotonMaps::build(*f.scene, ps);
    EXPECT_EQ(direct->stats().irradiance_points, 0u);
    EXPECT_LT(direct->bytes(), f.maps->bytes());
    pm::RenderOptions ro;
    ro.photons_view = false;
    ro.record_caches = false;
    const pm::Frame a = pm::render(*f.scene, *f.maps, f.scene->camera(0), f.render, ro);
    const pm::Frame b = pm::render(*f.scene, *direct, f.scene->camera(0), f.render, ro);
    ASSERT_TRUE(b.has(pm::Layer::indirect));
    EXPECT_NEAR(mean_of(b.layer(pm::Layer::indirect)) / mean_of(a.layer(pm::Layer::indirect)), 1.0, 0.03);
}

TEST(Progressive, ARefineMaskChoosesThePixelsRefined) {
    const Fixture f = glass(32);
    pm::RenderOptions ro;
    ro.photons_view = false;
    ro.refine_mask = std::make_shared<std::vector<std::uint8_t>>(32 * 32, 0);
    const pm::Frame none = pm::render(*f.scene, *f.maps, f.scene->camera(0), f.render, ro);
    EXPECT_DOUBLE_EQ(none.mean_spp, double(f.render.spp));
    auto all = std::make_shared<std::vector<std::uint8_t>>(32 * 32, 1);
    ro.refine_mask = all;
    const pm::Frame every = pm::render(*f.scene, *f.maps, f.scene->camera(0), f.render, ro);
    EXPECT_DOUBLE_EQ(every.mean_spp, double(f.render.max_spp));
    ro.refine_mask = std::make_shared<std::vector<std::uint8_t>>(10, 1);
    EXPECT_THROW(pm::render(*f.scene, *f.maps, f.scene->camera(0), f.render, ro), pm::SettingsError);
}

} // namespace
