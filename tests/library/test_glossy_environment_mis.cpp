// The environment's light on a glossy plane, estimated three ways: the
// environment's own samples only (its importance sampler, or the cosine lobe
// for a constant sky), the lobe's BSDF samples only, and both by MIS (power
// heuristic). All three must agree in the mean: nothing counted twice or
// missed. BSDF sampling alone is poor on a rough lobe (at roughness 1 half of
// GGX's visible-normal samples reflect below the horizon) and under a small
// bright patch; cosine sampling alone is poor on a sharp lobe. MIS stays near
// the better one everywhere and is the lowest over all of them; a sharp lobe
// under a constant sky keeps its own samples alone (environment_direct.hpp).
#include "../support/gltf_builder.hpp"
#include "../support/hdr_images.hpp"
#include "../support/strategy_comparison.hpp"
#include "render/environment_direct.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

using namespace pm::detail;

namespace {

struct Config {
    const char* name;
    float roughness;
    bool patch; // a small bright patch in a black sky (else a constant white sky)
};

pm::LoadOptions with_environment(bool patch) {
    pm::LoadOptions o{.allow_external_files = false, .source_name = "test scene"};
    o.environment = patch ? pm::Environment{glm::vec3(1.0f), {},
                                            pm::test::encode_rgbe(pm::test::patch_image(64, 32, 20, 24, 6, 9, 64.0f))}
                          : pm::Environment::constant(glm::vec3(1.0f));
    return o;
}

// Per-pixel mean and variance of the specular layer (where a glossy lobe's environment light lands).
std::vector<pm::test::Moments> estimate(const Config& c, GlossyStrategy strategy, int n) {
    pm::test::GltfBuilder b;
    const float s = 5.0f;
    b.quad({-s, 0, -s}, {-s, 0, s}, {s, 0, s}, {s, 0, -s}, b.mirror(glm::vec3(0.9f), c.roughness)); // faces +y
    b.camera({-0.5f, 1, 0}, pm::test::look_rotation(glm::normalize(glm::vec3(0.5f, -1, 0))), 0.8f);
    const auto scene = b.load(with_environment(c.patch));
    const pm::test::DirectOnlyIntegrator rig(*scene, strategy);
    const Integrator& integrator = rig.integrator;
    std::vector<pm::test::Moments> out;
    ComponentClock clock;
    const glm::vec3 eye(-0.5f, 1.0f, 0.0f);
    for (float x : {-0.3f, -0.1f, 0.0f, 0.1f, 0.3f}) {
        const Ray ray{eye, glm::normalize(glm::vec3(x, 0.0f, 0.05f) - eye)};
        out.push_back(pm::test::moments_of(n, [&](int i) {
            Rng rng(13, RngDomain::tests, std::uint64_t(i));
            return double(integrator.sample(ray, rng, clock)[pm::Layer::specular].x);
        }));
    }
    return out;
}

} // namespace

TEST(GlossyEnvironmentMis, StrategiesAgreeAndMisHasTheLowestVariance) {
    constexpr int n = 20'000;
    const Config configs[] = {{"white sky, roughness 1", 1.0f, false},
                              {"white sky, roughness 0.7", 0.7f, false},
                              {"white sky, roughness 0.15", 0.15f, false},
                              {"bright patch, roughness 0.6", 0.6f, true}};
    double total_light = 0.0, total_bsdf = 0.0, total_mis = 0.0;
    for (const Config& c : configs) {
        const auto light = estimate(c, GlossyStrategy::light, n);
        const auto bsdf = estimate(c, GlossyStrategy::bsdf, n);
        const auto mis = estimate(c, GlossyStrategy::mis, n);
        for (const auto& m : mis) ASSERT_GT(m.mean, 0.0) << c.name << ": the lobe sees the sky";
        const auto [v_light, v_bsdf, v_mis] = pm::test::compare_strategies(c.name, light, bsdf, mis, n);
        EXPECT_LE(v_mis, 3.0 * std::min(v_light, v_bsdf)) << c.name;
        if (c.patch || c.roughness >= kConstantSkyNeeRoughness)
            EXPECT_LT(v_mis, 0.5 * v_bsdf) << c.name << ": the environment's samples must pay where they run";
        else // a sharp lobe under a constant sky keeps its own samples alone
            EXPECT_NEAR(v_mis, v_bsdf, 1e-9 * v_bsdf) << c.name;
        total_light += v_light;
        total_bsdf += v_bsdf;
        total_mis += v_mis;
    }
    EXPECT_LT(total_mis, std::min(total_light, total_bsdf));
}
