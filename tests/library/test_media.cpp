// Absorbing media (KHR_materials_volume): which media contain a point, photon
// power on segments inside a medium (entered through an interface and
// leaving a diffuse object inside it), the effects analysis, and degenerate
// attenuation values.
#include "../support/gltf_builder.hpp"

#include "photons/photon_tracer.hpp"
#include "scene/medium_probe.hpp"
#include <photonmap/photonmap.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace {

// Glass of the given ior; attenuation_distance <= 0 leaves attenuation out;
// specular_factor 0 with ior 1 lets light through unreflected (t = 1).
nlohmann::json glass_json(glm::vec3 color, double distance, double ior = 1.5, double specular_factor = 1.0,
                          double thickness = 1.0) {
    nlohmann::json volume = {{"thicknessFactor", thickness}};
    if (distance > 0.0) {
        volume["attenuationDistance"] = distance;
        volume["attenuationColor"] = {color.x, color.y, color.z};
    }
    return {{"pbrMetallicRoughness", {{"baseColorFactor", {1, 1, 1, 1}}, {"metallicFactor", 0.0}, {"roughnessFactor", 0.0}}},
            {"extensions",
             {{"KHR_materials_transmission", {{"transmissionFactor", 1.0}}},
              {"KHR_materials_ior", {{"ior", ior}}},
              {"KHR_materials_specular", {{"specularFactor", specular_factor}}},
              {"KHR_materials_volume", volume}}}};
}

const glm::vec3 kColor(0.5f, 0.7f, 0.9f);

const pm::Material* innermost(const pm::detail::SceneData& d, glm::vec3 p) {
    return pm::detail::media_at(d, p).innermost();
}

} // namespace

TEST(Media, BeerLambertHasNoNaNAtTheLimits) {
    using pm::detail::beer_lambert;
    const glm::vec3 sigma(0.0f, 1.0f, 1e30f);
    EXPECT_EQ(beer_lambert(sigma, 0.0f), glm::vec3(1.0f));             // no length: no attenuation, even at 1e30
    EXPECT_EQ(beer_lambert(sigma, INFINITY), glm::vec3(1.0f, 0.0f, 0.0f)); // open volume: sigma 0 still 1
    const glm::vec3 t = beer_lambert(sigma, 2.0f);
    EXPECT_EQ(t.x, 1.0f);
    EXPECT_NEAR(t.y, std::exp(-2.0f), 1e-7f);
    EXPECT_EQ(t.z, 0.0f);
}

// Nested solids: an absorbing box holding a clear box holding a second
// absorbing box, plus a separate absorbing sphere; the walk names the
// innermost medium at points in each region, and nothing outside.
TEST(Media, MediaAtFindsTheInnermostOfNestedSolids) {
    pm::test::GltfBuilder b;
    const int outer = b.raw_material(glass_json(kColor, 1.0));
    const int clear = b.raw_material(glass_json(glm::vec3(1.0f), 0.0));
    const int inner = b.raw_material(glass_json(glm::vec3(0.2f), 2.0));
    b.box({-3, -3, -3}, {3, 3, 3}, outer, false);
    b.box({-2, -2, -2}, {2, 2, 2}, clear, false);
    b.box({-1, -1, -1}, {1, 1, 1}, inner, false);
    b.sphere({6, 0, 0}, 1.0f, outer);
    const auto scene = b.load();
    const auto& d = scene->data();
    EXPECT_EQ(innermost(d, {0, 0, 0}), &d.materials[std::size_t(inner)]);
    EXPECT_EQ(pm::detail::media_at(d, {0, 0, 0}).size(), 3);
    EXPECT_EQ(innermost(d, {1.5f, 0.1f, 0.2f}), &d.materials[std::size_t(clear)]);
    EXPECT_EQ(innermost(d, {0.3f, 2.5f, -0.4f}), &d.materials[std::size_t(outer)]);
    EXPECT_EQ(innermost(d, {6.2f, -0.3f, 0.1f}), &d.materials[std::size_t(outer)]);
    EXPECT_EQ(pm::detail::media_at(d, {6.2f, -0.3f, 0.1f}).size(), 1);
    EXPECT_TRUE(pm::detail::media_at(d, {4.5f, 0, 0}).empty());
    EXPECT_TRUE(pm::detail::media_at(d, {0, 10, 0}).empty());
    EXPECT_TRUE(scene->effects().media.enabled);
}

// Directional light straight down onto the slab y in [0, 2] (ior 1, no
// specular layer: light passes unreflected and unbent) holding a diffuse
// floor at y = 0.5; a diffuse ceiling at y = 3 over x in [1, 4] outside.
//  - A photon stored on the ceiling's top arrived straight from the light: P0.
//  - One stored on the floor ran 1.5 in the medium: P0 T(1.5).
//  - One stored on the ceiling's underside left the floor (inside the
//    medium) along its stored direction w: 1.5 / w.y more in the medium,
//    P0 T(1.5) T(1.5 / w.y) (the diffuse bounce keeps the power: albedo /
//    probability = 1; max_depth 4 leaves no longer path to the underside).
// Each is checked per photon, so every segment's absorption is exact.
TEST(Media, PhotonPowerFollowsBeerLambertOnEverySegmentInTheMedium) {
    pm::test::GltfBuilder b;
    b.box({-5, 0, -5}, {5, 2, 5}, b.raw_material(glass_json(kColor, 2.0, 1.0, 0.0)), false);
    const int white = b.diffuse(glm::vec3(0.5f));
    b.quad({-4, 0.5f, -4}, {-4, 0.5f, 4}, {4, 0.5f, 4}, {4, 0.5f, -4}, white);
    b.quad({1, 3, -4}, {1, 3, 4}, {4, 3, 4}, {4, 3, -4}, white);
    b.directional_light(pm::test::look_rotation({0, -1, 0}), 1.0f);
    const auto scene = b.load();
    const auto& d = scene->data();
    ASSERT_TRUE(d.effects.media.enabled);
    const glm::dvec3 sigma = -glm::log(glm::dvec3(kColor)) / 2.0;
    auto beer = [&](double t) { return glm::exp(-sigma * t); };

    const auto photons = pm::detail::trace_photons(d, pm::detail::PhotonPass::global, 200'000, 4,
                                                   pm::detail::BsdfOptions{}, 7, {}, nullptr);
    glm::dvec3 p0(-1.0);
    for (const auto& p : photons)
        if (p.position.y > 2.5f && p.direction.y < -0.999f) p0 = glm::dvec3(p.power);
    ASSERT_GT(p0.x, 0.0) << "no photon reached the ceiling's top";
    int floor = 0, underside = 0, top = 0;
    double worst = 0.0;
    for (const auto& p : photons) {
        glm::dvec3 want;
        if (p.position.y > 2.5f && p.direction.y < 0.0f) {
            ++top;
            want = p0;
        } else if (p.position.y > 2.5f) {
            ++underside;
            want = p0 * beer(1.5) * beer(1.5 / double(p.direction.y));
        } else {
            ASSERT_LT(p.direction.y, -0.999f) << "the floor is lit only from above";
            ++floor;
            want = p0 * beer(1.5);
        }
        for (int c = 0; c < 3; ++c) {
            const double rel = double(p.power[c]) / want[c] - 1.0;
            worst = std::max(worst, std::abs(rel));
            ASSERT_NEAR(rel, 0.0, 1e-4) << "photon at y = " << p.position.y << " going " << p.direction.y
                                        << ", channel " << c;
        }
    }
    EXPECT_GT(floor, 10'000);
    EXPECT_GT(underside, 1'000);
    EXPECT_GT(top, 10'000);
    std::printf("%d floor, %d ceiling-underside, %d ceiling-top photons; worst relative error %.2g\n", floor,
                underside, top, worst);
}

// The light itself inside the medium: a point light inside an absorbing
// sphere (ior 1, t = 1) of radius 1; every photon leaves it through 1 of
// medium to a diffuse room outside, so each stored first hit carries P0 T(1).
TEST(Media, PhotonsFromALightInsideAMediumStartInIt) {
    pm::test::GltfBuilder b;
    b.sphere({0, 0, 0}, 1.0f, b.raw_material(glass_json(kColor, 1.0, 1.0, 0.0)), 96);
    b.box({-4, -4, -4}, {4, 4, 4}, b.diffuse(glm::vec3(0.5f)), true);
    b.point_light({0, 0, 0}, glm::vec3(1.0f), 1.0f);
    const auto scene = b.load();
    const auto& d = scene->data();
    const auto photons = pm::detail::trace_photons(d, pm::detail::PhotonPass::global, 20'000, 2,
                                                   pm::detail::BsdfOptions{}, 3, {}, nullptr);
    ASSERT_GT(photons.size(), 10'000u);
    const double p0 = 4.0 * M_PI / 20'000.0; // intensity 1 W/sr
    const glm::dvec3 want = p0 * glm::dvec3(kColor); // T(1) = attenuationColor at attenuationDistance 1
    // The tessellated sphere is within 0.1 % of radius 1: T over the chord is within 0.1 % x sigma.
    for (const auto& p : photons)
        for (int c = 0; c < 3; ++c) ASSERT_NEAR(double(p.power[c]) / want[c], 1.0, 2e-3) << "channel " << c;
}

TEST(Media, EffectsReportMediaOnlyWhenSomethingAbsorbs) {
    struct Case {
        const char* what;
        nlohmann::json material;
        bool media;
    };
    const Case cases[] = {
        {"absorbing solid glass", glass_json(kColor, 1.0), true},
        {"clear solid glass", glass_json(glm::vec3(1.0f), 0.0), false},
        {"attenuationColor 1", glass_json(glm::vec3(1.0f), 1.0), false},
        {"thin-walled (thicknessFactor 0)", glass_json(kColor, 1.0, 1.5, 1.0, 0.0), false},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.what);
        pm::test::GltfBuilder b;
        b.box({-1, -1, -1}, {1, 1, 1}, b.raw_material(c.material), false);
        b.point_light({0, 3, 0}, glm::vec3(1.0f), 1.0f);
        const auto scene = b.load();
        EXPECT_EQ(scene->effects().media.enabled, c.media) << scene->effects().media.reason;
        EXPECT_FALSE(scene->effects().media.reason.empty());
    }
    pm::test::GltfBuilder b;
    b.box({-1, -1, -1}, {1, 1, 1}, b.raw_material(glass_json(kColor, 1.0, 1.5, 1.0, 0.0)), false);
    b.point_light({0, 3, 0}, glm::vec3(1.0f), 1.0f);
    const auto scene = b.load();
    bool warned = false;
    for (const auto& w : scene->warnings()) warned |= w.find("attenuation ignored") != std::string::npos;
    EXPECT_TRUE(warned) << "attenuation on a thin-walled material is dropped with a warning";
}

// attenuationDistance tiny or huge, attenuationColor 0 or 1: finite images,
// never brighter than the clear glass (no energy gain), the tiny distance
// black behind the glass, the huge one equal to clear.
TEST(Media, DegenerateAttenuationStaysFiniteAndNeverAddsEnergy) {
    auto render_inside = [](glm::vec3 color, double distance) {
        pm::test::GltfBuilder b;
        b.box({-1, -1, -1}, {1, 1, 1}, b.raw_material(glass_json(color, distance)), false);
        b.quad({-9, -9, -3}, {9, -9, -3}, {9, 9, -3}, {-9, 9, -3}, b.emissive(glm::vec3(1.0f), glm::vec3(0.5f)));
        b.point_light({0, 0, 0}, glm::vec3(1.0f), 1.0f); // inside the glass: NEE and photons start in the medium
        const auto scene = b.load();
        pm::PhotonSettings ps;
        ps.global_photons = 5000;
        ps.caustic_photons = 5000;
        const auto maps = pm::PhotonMaps::build(*scene, ps);
        pm::RenderSettings rs;
        rs.width = rs.height = 8;
        rs.spp = 2;
        const pm::Frame f = pm::render(*scene, *maps, pm::Camera::look_at({0, 0, 0.5f}, {0, 0, -1}, {0, 1, 0}, 0.5f), rs);
        EXPECT_EQ(f.non_finite_samples, 0u);
        double sum = 0.0;
        for (float v : f.layer(pm::Layer::combined).rgb) {
            EXPECT_TRUE(std::isfinite(v));
            sum += v;
        }
        return sum;
    };
    const double clear = render_inside(glm::vec3(1.0f), 0.0);
    ASSERT_GT(clear, 0.0);
    const double tiny = render_inside(kColor, 1e-30), huge = render_inside(kColor, 1e30);
    const double black = render_inside(glm::vec3(0.0f), 1.0), white = render_inside(glm::vec3(1.0f), 1.0);
    for (const double v : {tiny, huge, black, white}) EXPECT_LE(v, clear * (1.0 + 1e-6));
    EXPECT_EQ(tiny, 0.0);
    EXPECT_NEAR(huge / clear, 1.0, 1e-4);
    EXPECT_NEAR(white / clear, 1.0, 1e-12);
    EXPECT_LT(black, 0.05 * clear);
    // attenuationDistance 0 would be an infinite coefficient: the extension requires > 0, and so does the loader.
    pm::test::GltfBuilder zero;
    nlohmann::json m = glass_json(kColor, 1.0);
    m["extensions"]["KHR_materials_volume"]["attenuationDistance"] = 0.0;
    zero.box({-1, -1, -1}, {1, 1, 1}, zero.raw_material(m), false);
    EXPECT_THROW(zero.load(), pm::SceneError);
    std::printf("sum of the image: clear %.4g, D = 1e-30 %.4g, D = 1e30 %.4g, colour 0 %.4g, colour 1 %.4g\n", clear,
                tiny, huge, black, white);
}
