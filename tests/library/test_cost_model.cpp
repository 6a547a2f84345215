// The cost model (pm::estimate): the pilot trace's counts, and predictions
// that move with the work as each phase's form says. The fit itself is
// checked against measured runs by bench/fit_cost_model.py, not here:
// timings belong in benchmarks.
#include <photonmap/photonmap.hpp>

#include <gtest/gtest.h>

namespace {

std::shared_ptr<const pm::Scene> glass() {
    return pm::Scene::load(PHOTONMAP_SCENES_DIR "/cornell-glass/cornell-glass.gltf");
}

TEST(CostModel, ThePilotCountsWhatTheBuildStoresAndIsDeterministic) {
    const auto scene = glass();
    pm::PhotonSettings ps;
    ps.global_photons = 40'000;
    ps.caustic_photons = 200'000;
    const pm::WorkProfile a = pm::profile_work(*scene, ps), b = pm::profile_work(*scene, ps);
    EXPECT_EQ(a.global_stored_per_emitted, b.global_stored_per_emitted);
    EXPECT_EQ(a.caustic_stored_per_emitted, b.caustic_stored_per_emitted);
    EXPECT_TRUE(a.global_map && a.caustic_map);
    EXPECT_EQ(a.triangles, scene->triangle_count());
    // A closed box stores several bounces per photon; the caustic map few.
    EXPECT_GT(a.global_stored_per_emitted, 1.0);
    EXPECT_GT(a.caustic_stored_per_emitted, 0.0);
    EXPECT_LT(a.caustic_stored_per_emitted, 0.5);

    const pm::BuildCost predicted = pm::estimate_build(a, ps);
    const auto maps = pm::PhotonMaps::build(*scene, ps);
    const auto& st = maps->stats();
    EXPECT_NEAR(double(predicted.global_stored), double(st.global_stored), 0.05 * double(st.global_stored));
    EXPECT_NEAR(double(predicted.caustic_stored), double(st.caustic_stored), 0.15 * double(st.caustic_stored));
    EXPECT_GE(predicted.peak_bytes, predicted.map_bytes);
    const double bytes_ratio = double(maps->bytes()) / double(predicted.map_bytes);
    EXPECT_GT(bytes_ratio, 1.0 / pm::cost_bounds().build_bytes);
    EXPECT_LT(bytes_ratio, pm::cost_bounds().build_bytes);
}

TEST(CostModel, OnlyTheMapsTheSceneCallsForAreCosted) {
    const auto empty = pm::Scene::load(PHOTONMAP_SCENES_DIR "/cornell-empty/cornell-empty.gltf");
    pm::PhotonSettings ps;
    const pm::WorkProfile w = pm::profile_work(*empty, ps);
    EXPECT_TRUE(w.global_map);
    EXPECT_FALSE(w.caustic_map); // diffuse only: no caustic map, no caustic photons costed
    EXPECT_EQ(w.caustic_stored_per_emitted, 0.0);
    pm::PhotonSettings more = ps;
    more.caustic_photons *= 10;
    EXPECT_EQ(pm::estimate_build(w, ps).seconds, pm::estimate_build(w, more).seconds);
}

TEST(CostModel, PredictionsGrowWithTheWork) {
    const auto scene = glass();
    pm::PhotonSettings ps;
    pm::RenderSettings rs;
    const pm::WorkProfile w = pm::profile_work(*scene, ps);
    pm::PhotonSettings twice = ps;
    twice.global_photons *= 2;
    twice.caustic_photons *= 2;
    const pm::BuildCost b1 = pm::estimate_build(w, ps), b2 = pm::estimate_build(w, twice);
    EXPECT_GT(b2.seconds, 1.5 * b1.seconds);
    EXPECT_GT(b2.map_bytes, b1.map_bytes);
    EXPECT_GT(b2.peak_bytes, b1.peak_bytes);

    pm::RenderSettings big = rs;
    big.width *= 2;
    big.height *= 2;
    const pm::FrameCost f1 = pm::estimate_frame(w, ps, rs), f4 = pm::estimate_frame(w, ps, big);
    EXPECT_GT(f4.seconds, 3.0 * f1.seconds);
    EXPECT_LT(f4.seconds, 4.5 * f1.seconds);
    EXPECT_GT(f1.cold_seconds, f1.seconds); // the first frame fills the records
    pm::RenderSettings more = rs;
    more.spp = 16;
    more.max_spp = 16;
    const pm::FrameCost fm = pm::estimate_frame(w, ps, more);
    EXPECT_GT(fm.seconds, f1.seconds);
    EXPECT_LT(fm.rmse, f1.rmse); // more samples, closer
    EXPECT_GT(fm.rmse, 0.0);

    // More BVH depth costs more per ray.
    pm::WorkProfile deep = w;
    deep.triangles = 1'000'000;
    EXPECT_GE(pm::estimate_frame(deep, ps, rs).seconds, f1.seconds);
    EXPECT_GE(pm::estimate_build(deep, ps).seconds, b1.seconds);
    // Threads share the work.
    EXPECT_LE(pm::estimate_frame(w, ps, rs, {1}).seconds, 2.0 * pm::estimate_frame(w, ps, rs, {2}).seconds + 1e-9);
}

TEST(CostModel, BoundsAreStatedAndAtLeastOne) {
    const pm::CostBounds b = pm::cost_bounds();
    for (double v : {b.build_seconds, b.build_bytes, b.frame_seconds, b.rmse}) {
        EXPECT_GE(v, 1.0);
        EXPECT_LT(v, 10.0);
    }
}

} // namespace
