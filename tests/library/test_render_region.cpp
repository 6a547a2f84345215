// A region of a frame is bit-identical to the same pixels of the whole frame,
// in every layer; regions outside the frame are a SettingsError.
#include <photonmap/photonmap.hpp>

#include <gtest/gtest.h>

#include <cstring>

namespace {

struct Fixture {
    std::shared_ptr<const pm::Scene> scene = pm::Scene::load(PHOTONMAP_SCENES_DIR "/cornell-glass/cornell-glass.gltf");
    std::shared_ptr<const pm::PhotonMaps> maps = [this] {
        pm::PhotonSettings ps;
        ps.global_photons = 20'000;
        ps.caustic_photons = 50'000;
        return pm::PhotonMaps::build(*scene, ps);
    }();
    pm::RenderSettings rs = [] {
        pm::RenderSettings r;
        r.width = 37; // odd sizes: regions cut across the renderer's 16-pixel tiles
        r.height = 29;
        r.spp = 2;
        r.gather_rays = 2;
        return r;
    }();
};

Fixture& fixture() {
    static Fixture f;
    return f;
}

} // namespace

class RenderRegion : public ::testing::TestWithParam<int> {};

// max_spp 0: uniform spp; 6: the adaptive second pass, whose decision reads
// the first pass around each pixel (also outside the region).
TEST_P(RenderRegion, RegionsEqualThePixelsOfTheWholeFrame) {
    Fixture& f = fixture();
    f.rs.max_spp = GetParam();
    const pm::Frame whole = pm::render(*f.scene, *f.maps, f.scene->camera(0), f.rs);
    for (const pm::PixelRegion r : {pm::PixelRegion{0, 0, 37, 29}, pm::PixelRegion{5, 3, 22, 20},
                                    pm::PixelRegion{36, 28, 37, 29}, pm::PixelRegion{17, 0, 37, 11}}) {
        pm::RenderOptions o;
        o.region = r;
        const pm::Frame part = pm::render(*f.scene, *f.maps, f.scene->camera(0), f.rs, o);
        ASSERT_EQ(part.width, r.width());
        ASSERT_EQ(part.height, r.height());
        int compared = 0;
        for (pm::Layer l : pm::kAllLayers) {
            ASSERT_EQ(part.has(l), whole.has(l));
            if (!whole.has(l)) continue;
            const auto& a = whole.layer(l).rgb;
            const auto& b = part.layer(l).rgb;
            for (int y = r.y0; y < r.y1; ++y)
                for (int x = r.x0; x < r.x1; ++x)
                    for (int c = 0; c < 3; ++c) {
                        const float wv = a[(std::size_t(y) * 37 + x) * 3 + c];
                        const float pv = b[(std::size_t(y - r.y0) * r.width() + (x - r.x0)) * 3 + c];
                        // Bitwise: memcmp semantics, so -0/NaN differences would show too.
                        ASSERT_EQ(std::memcmp(&wv, &pv, sizeof wv), 0)
                            << pm::to_string(l) << " at " << x << "," << y;
                        ++compared;
                    }
        }
        EXPECT_GT(compared, 0);
    }
}

INSTANTIATE_TEST_SUITE_P(Sampling, RenderRegion, ::testing::Values(0, 6));

TEST(RenderRegionErrors, RegionOutsideTheFrameIsASettingsError) {
    Fixture& f = fixture();
    for (const pm::PixelRegion r : {pm::PixelRegion{0, 0, 38, 29}, pm::PixelRegion{-1, 0, 5, 5},
                                    pm::PixelRegion{5, 5, 5, 9}, pm::PixelRegion{9, 5, 4, 9}}) {
        pm::RenderOptions o;
        o.region = r;
        try {
            (void)pm::render(*f.scene, *f.maps, f.scene->camera(0), f.rs, o);
            ADD_FAILURE() << "no error for region " << r.x0 << "," << r.y0 << "," << r.x1 << "," << r.y1;
        } catch (const pm::SettingsError& e) {
            EXPECT_NE(std::string(e.what()).find("region"), std::string::npos) << e.what();
        }
    }
}
