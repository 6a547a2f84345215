// Progressive photon mapping is consistent: on cornell-glass with few
// photons per pass (so that the first pass's blur dominates its error), the
// error against the independent reference keeps falling as passes add up,
// past what more samples of one pass's maps could reach, and the frame's
// own error estimate follows it.
#include <photonmap/photonmap.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <map>

namespace {

TEST(ProgressiveConsistency, ErrorKeepsFallingOverPasses) {
    const auto scene = pm::Scene::load(PHOTONMAP_SCENES_DIR "/cornell-glass/cornell-glass.gltf");
    // 512 / 8: the reference's residual noise (0.009 per pixel) averages to 0.0011.
    const pm::Image reference = pm::downsample(pm::read_exr(PHOTONMAP_SCENES_DIR "/cornell-glass/reference.exr"), 8);
    constexpr double kResidual = 0.009 / 8.0;
    pm::PhotonSettings ps;
    pm::RenderSettings rs;
    pm::apply_quality("default", ps, rs);
    ps.global_photons = 10'000;
    ps.caustic_photons = 50'000;
    rs.width = rs.height = 64;
    const auto maps = pm::PhotonMaps::build(*scene, ps);

    std::map<int, double> measured, estimated;
    pm::ProgressiveOptions o;
    o.max_passes = 48;
    o.render.photons_view = false;
    o.on_pass = [&](const pm::Frame& f, const pm::PassReport& r) {
        const double e = pm::rmse(f.layer(pm::Layer::combined), reference);
        measured[f.passes] = std::sqrt(std::max(0.0, e * e - kResidual * kResidual));
        estimated[f.passes] = r.error.rmse;
        return true;
    };
    const pm::Frame f = pm::render_progressive(*scene, *maps, scene->camera(0), rs, o);
    ASSERT_EQ(f.passes, 48);
    for (const auto& [n, e] : measured) RecordProperty("net_rmse_pass_" + std::to_string(n), std::to_string(e));

    // The first maps rendered with many more samples: the floor a single
    // set of maps keeps however long it renders.
    pm::RenderSettings many = rs;
    many.spp = 64;
    many.max_spp = 64;
    pm::RenderOptions ro;
    ro.photons_view = false;
    const double e1 = pm::rmse(pm::render(*scene, *maps, scene->camera(0), many, ro).layer(pm::Layer::combined),
                               reference);
    const double floor_one_map = std::sqrt(std::max(0.0, e1 * e1 - kResidual * kResidual));

    EXPECT_LT(measured[6], measured[1]);
    EXPECT_LT(measured[12], measured[6]);
    EXPECT_LT(measured[24], measured[12]);
    EXPECT_LT(measured[48], measured[24]);
    EXPECT_LT(measured[48], 0.8 * floor_one_map) << "48 passes against one map's floor " << floor_one_map;
    // Past the first pass the error falls at a log-log slope of at least
    // 1/4 (the density estimate's asymptote is 1/3, the gather's noise 1/2).
    const double slope = std::log(measured[48] / measured[6]) / std::log(48.0 / 6.0);
    EXPECT_LT(slope, -0.25);
    // The estimate tracks the measurement within a factor of 1.5 from pass 6 on.
    for (int n : {6, 12, 24, 48}) {
        EXPECT_GT(estimated[n], measured[n] / 1.5) << n;
        EXPECT_LT(estimated[n], measured[n] * 1.5) << n;
    }
}

} // namespace
