// Query parsing is a pure function: settings from the parameter list, or a
// QueryError naming the bad parameter, and nothing else thrown.
#include "query_params.hpp"

#include <photonmap/quality.hpp>

#include <gtest/gtest.h>

#include <random>

namespace {

using pmd::QueryError;
using pmd::QueryParams;

std::string bad_parameter(const QueryParams& q, bool frame = true) {
    try {
        if (frame) pmd::parse_frame_query(q, {});
        else pmd::parse_photon_query(q, {});
    } catch (const QueryError& e) {
        return e.parameter();
    }
    return "<accepted>";
}

TEST(QueryParams, DefaultsAreTheLibraryDefaults) {
    const pmd::FrameQuery q = pmd::parse_frame_query({}, {});
    const pm::RenderSettings defaults;
    EXPECT_EQ(q.render.width, defaults.width);
    EXPECT_EQ(q.render.spp, defaults.spp);
    EXPECT_EQ(q.render.gather_rays, defaults.gather_rays);
    EXPECT_EQ(q.layer, pm::Layer::combined);
    EXPECT_EQ(q.format, pmd::ImageFormat::png);
    ASSERT_TRUE(std::holds_alternative<pmd::SceneCamera>(q.camera));
    EXPECT_EQ(std::get<pmd::SceneCamera>(q.camera).index, 0u);
    const pm::PhotonSettings p = pmd::parse_photon_query({}, {});
    EXPECT_EQ(p.global_photons, pm::PhotonSettings{}.global_photons);
}

TEST(QueryParams, ParsesCameraRenderAndOutput) {
    const pmd::FrameQuery q = pmd::parse_frame_query(
        {{"eye", "1,2,3"}, {"target", "0,0,0"}, {"yfov", "0.5"}, {"width", "64"}, {"height", "32"}, {"spp", "9"},
         {"layer", "caustic"}, {"format", "exr"}, {"wait", "1000"}},
        {});
    const auto& cam = std::get<pmd::LookAtCamera>(q.camera);
    EXPECT_FLOAT_EQ(cam.eye.y, 2.0f);
    EXPECT_FLOAT_EQ(cam.up.y, 1.0f);
    EXPECT_FLOAT_EQ(cam.yfov, 0.5f);
    EXPECT_EQ(q.render.width, 64);
    EXPECT_EQ(q.render.height, 32);
    EXPECT_EQ(q.layer, pm::Layer::caustic);
    EXPECT_EQ(q.format, pmd::ImageFormat::exr);
    EXPECT_DOUBLE_EQ(q.wait_seconds, pmd::Limits{}.max_wait_seconds); // capped
}

TEST(QueryParams, QualityPresetIsABaselineThatExplicitFieldsOverride) {
    const pmd::FrameQuery q = pmd::parse_frame_query({{"spp", "2"}, {"quality", "final"}}, {});
    EXPECT_EQ(q.render.spp, 2);
    const pm::PhotonSettings p = pmd::parse_photon_query({{"quality", "preview"}}, {});
    EXPECT_LT(p.global_photons, pm::PhotonSettings{}.global_photons);
    EXPECT_EQ(bad_parameter({{"quality", "ultra"}}, false), "quality");
}

TEST(QueryParams, NamesTheBadParameter) {
    EXPECT_EQ(bad_parameter({{"width", "abc"}}), "width");
    EXPECT_EQ(bad_parameter({{"width", "0"}}), "width");
    EXPECT_EQ(bad_parameter({{"spp", "2000"}}), "spp");            // over Limits::max_spp
    EXPECT_EQ(bad_parameter({{"width", "16384"}, {"height", "16384"}}), "width"); // over max_pixels
    EXPECT_EQ(bad_parameter({{"caustic_radius", "2"}}), "caustic_radius");
    EXPECT_EQ(bad_parameter({{"eye", "1,2"}}), "eye");
    EXPECT_EQ(bad_parameter({{"eye", "1,2,3"}}), "target");
    EXPECT_EQ(bad_parameter({{"camera", "1"}, {"eye", "1,2,3"}, {"target", "0,0,0"}}), "camera");
    EXPECT_EQ(bad_parameter({{"layer", "x"}}), "layer");
    EXPECT_EQ(bad_parameter({{"seed", "1"}, {"seed", "2"}}), "seed");
    EXPECT_EQ(bad_parameter({{"bogus", "1"}}), "bogus");
    EXPECT_EQ(bad_parameter({{"global_photons", "1000000000"}}, false), "global_photons");
    EXPECT_EQ(bad_parameter({{"caustics", "maybe"}}, false), "caustics");
    EXPECT_EQ(bad_parameter({{"width", "64"}}, false), "width"); // not a photon setting
}

TEST(QueryParams, ToneCurveAuxLayersAndSceneNames) {
    const pmd::FrameQuery q = pmd::parse_frame_query({{"tonemap", "aces"}, {"aux", "on"}, {"format", "exr"}}, {});
    EXPECT_EQ(q.tone, pm::ToneCurve::aces);
    EXPECT_TRUE(q.aux_layers);
    EXPECT_EQ(bad_parameter({{"tonemap", "sepia"}}), "tonemap");
    EXPECT_EQ(bad_parameter({{"aux", "yes"}}), "aux");
    EXPECT_EQ(pmd::parse_scene_name({{"name", "my box.gltf"}, {"global_photons", "10"}}), "my box.gltf");
    EXPECT_EQ(pmd::parse_scene_name({}), "");
    EXPECT_THROW(pmd::parse_scene_name({{"name", "a\nb"}}), QueryError);
    EXPECT_THROW(pmd::parse_scene_name({{"name", std::string(201, 'x')}}), QueryError);
    // The photon query leaves `name` to parse_scene_name.
    EXPECT_NO_THROW(pmd::parse_photon_query({{"name", "x"}}, {}));
}

TEST(QueryParams, RandomInputOnlyEverThrowsQueryError) {
    const std::vector<std::string> keys = {"width", "height", "spp", "eye", "target", "up", "yfov", "camera", "layer",
                                           "format", "wait", "seed", "caustic_radius", "quality", "global_photons",
                                           "caustics", "x"};
    const std::string alphabet = "0123456789,.-+eEnaifx ";
    std::mt19937 rng(7);
    for (int i = 0; i < 20000; ++i) {
        QueryParams q;
        const int n = int(rng() % 4);
        for (int k = 0; k < n; ++k) {
            std::string v;
            const int len = int(rng() % 12);
            for (int c = 0; c < len; ++c) v += alphabet[rng() % alphabet.size()];
            q.emplace_back(keys[rng() % keys.size()], v);
        }
        for (bool frame : {true, false}) {
            try {
                if (frame) pmd::parse_frame_query(q, {});
                else pmd::parse_photon_query(q, {});
            } catch (const QueryError&) {
            } catch (const std::exception& e) {
                FAIL() << "unexpected exception: " << e.what();
            }
        }
    }
}

} // namespace

TEST(QueryParams, ProgressiveAndConvergeBoundTheirPasses) {
    const pmd::FrameQuery plain = pmd::parse_frame_query({}, {});
    EXPECT_FALSE(plain.progressive);
    EXPECT_FALSE(plain.converge);
    EXPECT_EQ(plain.time_budget, 0.0);

    pmd::Limits limits;
    limits.max_progressive_seconds = 100.0;
    const pmd::FrameQuery p = pmd::parse_frame_query({{"progressive", "1"}, {"max_passes", "5"}}, limits);
    EXPECT_TRUE(p.progressive);
    EXPECT_EQ(p.max_passes, 5);
    EXPECT_EQ(p.time_budget, pmd::kDefaultProgressiveSeconds); // a default budget bounds every stream
    const pmd::FrameQuery cut = pmd::parse_frame_query({{"progressive", "true"}, {"time_budget", "1000"}}, limits);
    EXPECT_EQ(cut.time_budget, 100.0);

    // converge: the default preset's settings, refined.
    const pmd::FrameQuery c = pmd::parse_frame_query({{"quality", "converge"}}, {});
    pm::PhotonSettings photons;
    pm::RenderSettings preset;
    pm::apply_quality("default", photons, preset);
    EXPECT_TRUE(c.converge);
    EXPECT_FALSE(c.progressive);
    EXPECT_EQ(c.render.spp, preset.spp);
    EXPECT_EQ(c.render.gather_rays, preset.gather_rays);

    EXPECT_EQ(bad_parameter({{"progressive", "yes please"}}), "progressive");
    EXPECT_EQ(bad_parameter({{"progressive", "1"}, {"max_passes", "0"}}), "max_passes");
    EXPECT_EQ(bad_parameter({{"max_passes", "4"}}), "max_passes"); // only with passes to bound
    EXPECT_EQ(bad_parameter({{"quality", "converged"}}), "quality");
    // Uploads have no passes: converge is not a photon preset.
    EXPECT_EQ(bad_parameter({{"quality", "converge"}}, false), "quality");
    // A path's frames take neither.
    EXPECT_THROW(pmd::parse_frame_query({{"progressive", "1"}}, {}, false), QueryError);
    EXPECT_THROW(pmd::parse_frame_query({{"quality", "converge"}}, {}, false), QueryError);
}

TEST(QueryParams, RegionIsATileOfTheFrame) {
    const pmd::FrameQuery q = pmd::parse_frame_query({{"width", "64"}, {"height", "32"}, {"region", "16,8,48,32"}}, {});
    ASSERT_TRUE(q.region.has_value());
    EXPECT_EQ(q.region->x0, 16);
    EXPECT_EQ(q.region->y1, 32);
    EXPECT_EQ(q.region->width(), 32);
    EXPECT_FALSE(pmd::parse_frame_query({}, {}).region.has_value());
    for (const char* bad : {"0,0,65,32", "0,0,64,33", "5,5,5,9", "9,0,4,9", "1,2,3", "1,2,3,4,5", "-1,0,4,4", "a,0,4,4", ""})
        EXPECT_EQ(bad_parameter({{"width", "64"}, {"height", "32"}, {"region", bad}}), "region") << bad;
}

TEST(QueryParams, PixelLimitAppliesToTheRegion) {
    pmd::Limits limits;
    limits.max_pixels = 1024;
    // A 64 x 64 frame is past the limit; a 32 x 32 tile of it is not.
    EXPECT_THROW(pmd::parse_frame_query({{"width", "64"}, {"height", "64"}}, limits), QueryError);
    EXPECT_NO_THROW(pmd::parse_frame_query({{"width", "64"}, {"height", "64"}, {"region", "0,0,32,32"}}, limits));
    EXPECT_THROW(pmd::parse_frame_query({{"width", "64"}, {"height", "64"}, {"region", "0,0,33,32"}}, limits), QueryError);
}
