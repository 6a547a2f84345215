// Scenes with independent references, held to them by region (the way
// tests/library/test_cornell_reference.cpp holds cornell-glass).
#include <photonmap/photonmap.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace {

struct Rendered {
    pm::Frame frame;
    pm::Image reference;
};

// The scene's camera 0 at 128^2 with the default settings; the 512^2
// reference box-filtered to the same pixel footprint.
Rendered render_at_128(const std::string& name) {
    const std::string dir = PHOTONMAP_SCENES_DIR "/" + name + "/";
    const auto scene = pm::Scene::load(dir + name + ".gltf");
    const auto maps = pm::PhotonMaps::build(*scene, pm::PhotonSettings{});
    pm::RenderSettings rs;
    rs.width = rs.height = 128;
    Rendered r{pm::render(*scene, *maps, scene->camera(0), rs), {}};
    r.reference = pm::downsample(pm::read_exr(dir + "reference.exr"), 4);
    EXPECT_TRUE(pm::all_finite_non_negative(r.frame.layer(pm::Layer::combined)));
    return r;
}

} // namespace

// cornell-glossy: the Cornell box with a rough gold sphere (glTF conductor,
// roughness 0.35) and a white Lambert sphere, lit by the area light and a point
// light; reference by Mitsuba 3 and LuxCore agreeing (scenes/README.md).
// Without next-event estimation on the glossy lobe the gold sphere loses the
// point light's highlight (by a fifth to a third in its highlight region, and
// by a tenth to a quarter over the sphere); the walls are right either way.
TEST(CornellGlossyReference, RegionMeansMatchTheReference) {
    const Rendered r = render_at_128("cornell-glossy");
    const pm::Image& img = r.frame.layer(pm::Layer::combined);
    // Tolerances: the reference's noise is < 1 % of a region mean (the
    // highlight region, 9 x 8 px here, ~1.5 %). Walls, floor, ceiling and the
    // Lambert sphere: 5 %, as for cornell-glass (photon-map blur and gather
    // noise are ~1 %). The gold sphere: 5 % over the sphere; 8 % in the
    // highlight, whose peak the reference resolves better than 16 spp do,
    // and where Mitsuba's separable Smith G (the reference) sits ~1-2 % below
    // glTF's height-correlated one (what photonmap renders).
    for (const auto& [name, rect] :
         pm::read_regions(PHOTONMAP_SCENES_DIR "/cornell-glossy/regions.json", "cornell-glossy", 128, 128)) {
        const double tol = name == "gold_highlight" ? 0.08 : 0.05;
        const glm::dvec3 a = pm::mean_rgb(img, rect), b = pm::mean_rgb(r.reference, rect);
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(a[c], b[c], tol * b[c] + 0.002) << name << " channel " << c << ": " << a[c] << " vs " << b[c];
    }
}

// cornell-plastic: the box with default glTF dielectric walls (roughness 0.5,
// specularFactor 1, ior 1.5), a rough copper sphere and a Lambert sphere; our
// own Mitsuba 3 reference (scenes/cornell-plastic/README.md). Mitsuba has no
// glTF fresnel_mix, so only the regions whose mean does not depend on how the
// plastic is modelled are held to it: two Mitsuba plastics of different
// angular shape, both calibrated to glTF's albedo, agree there within 1 %
// (README). Tolerance 5 % as for the other boxes: the reference's region noise
// is < 0.2 %, the model residual < 1 %, photon-map blur and gather noise ~1 %.
TEST(CornellPlasticReference, HeldRegionMeansMatchTheReference) {
    const Rendered r = render_at_128("cornell-plastic");
    const pm::Image& img = r.frame.layer(pm::Layer::combined);
    const auto regions =
        pm::read_regions(PHOTONMAP_SCENES_DIR "/cornell-plastic/regions.json", "cornell-plastic", 128, 128);
    int held = 0;
    for (const auto& [name, rect] : regions) {
        // Not held: floor_front (seen at ~75 deg from its normal) and the highlight, whose mean moved
        // 1.1 % and 1.6 % between two Mitsuba plastics (README).
        if (name == "floor_front" || name == "copper_highlight") continue;
        ++held;
        // The side walls and the ceiling are seen 60-75 deg from their normals, where
        // photonmap's diffuse base, (1 - A(mu_o)) of the layer's albedo (the
        // energy-conserving deviation, shading/gltf_bsdf.hpp), is 1-6 % darker than the
        // spec's (1 - F(VdotH)) base that the reference's plastic is calibrated to
        // (quadrature at roughness 0.5, F0 0.04: x0.989 at 60 deg, x0.962 at 70, x0.941
        // at 75); they read -3 to -5.5 % (seed to seed +-0.3 %), so they get 2 % more.
        const bool grazing = name == "left_wall_red" || name == "right_wall_green" || name == "ceiling";
        const double tol = grazing ? 0.07 : 0.05;
        const glm::dvec3 a = pm::mean_rgb(img, rect), b = pm::mean_rgb(r.reference, rect);
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(a[c], b[c], tol * b[c] + 0.002) << name << " channel " << c << ": " << a[c] << " vs " << b[c];
    }
    EXPECT_EQ(held, 6);
}
