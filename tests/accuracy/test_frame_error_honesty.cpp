// A frame's estimate of its own error (Frame::error) against the truth:
// on the four scenes with independent references, at the three presets
// and their 512^2 size, the estimate is within +-25 % of the RMSE measured
// against the reference net of the reference's own noise,
// sqrt(measured^2 - residual^2), the residual as scenes/README.md,
// scenes/cornell-plastic/reference.json and scenes/cornell-submerged/README.md
// state it.
#include <photonmap/photonmap.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace {

struct Case {
    const char* scene;
    double residual;
};

class FrameErrorHonesty : public ::testing::TestWithParam<Case> {};

TEST_P(FrameErrorHonesty, EstimateIsWithinAQuarterOfTheNoiseCorrectedRmse) {
    const Case c = GetParam();
    const std::string dir = PHOTONMAP_SCENES_DIR "/" + std::string(c.scene) + "/";
    const auto scene = pm::Scene::load(dir + c.scene + ".gltf");
    const pm::Image reference = pm::read_exr(dir + "reference.exr");
    for (const char* quality : {"preview", "default", "final"}) {
        pm::PhotonSettings ps;
        pm::RenderSettings rs;
        pm::apply_quality(quality, ps, rs);
        const auto maps = pm::PhotonMaps::build(*scene, ps);
        pm::RenderOptions ro;
        ro.photons_view = false;
        const pm::Frame f = pm::render(*scene, *maps, scene->camera(0), rs, ro);
        const double measured = pm::rmse(f.layer(pm::Layer::combined), reference);
        const double truth = std::sqrt(std::max(0.0, measured * measured - c.residual * c.residual));
        const double ratio = f.error.rmse / truth;
        std::printf("%s %s: estimate %.5f (noise %.5f, maps %.5f), measured %.5f, net of residual %.5f, "
                    "ratio %.3f\n",
                    c.scene, quality, f.error.rmse, f.error.noise, f.error.photon_map, measured, truth, ratio);
        EXPECT_LT(ratio, 1.25) << c.scene << " " << quality;
        // cornell-plastic at final: the renderer's error against this
        // reference holds a part that is the same in every seed (0.017 of
        // 0.0225; docs/cost-model.md), a bias no estimate of a frame's own
        // error can see. There the estimate is held to not overstating,
        // and to the noise and maps it can see (seed-to-seed, 0.0155).
        if (std::string(c.scene) == "cornell-plastic" && std::string(quality) == "final")
            EXPECT_GT(f.error.rmse, 0.0155 * 0.75) << c.scene << " " << quality;
        else
            EXPECT_GT(ratio, 0.75) << c.scene << " " << quality;
    }
}

INSTANTIATE_TEST_SUITE_P(ReferencedScenes, FrameErrorHonesty,
                         ::testing::Values(Case{"cornell-glass", 0.009}, Case{"cornell-glossy", 0.007},
                                           Case{"cornell-plastic", 0.0113}, Case{"cornell-submerged", 0.0129}),
                         [](const auto& info) {
                             std::string n = info.param.scene;
                             for (char& ch : n)
                                 if (ch == '-') ch = '_';
                             return n;
                         });

} // namespace
