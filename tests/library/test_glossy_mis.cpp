// Direct light on a glossy plane under a small area light, estimated three
// ways: next-event estimation only, BSDF sampling only, and both combined by
// MIS (power heuristic). All three must agree in the mean (nothing counted
// twice or missed). Each single strategy fails badly in one configuration
// (light sampling on a sharp lobe under a large light, BSDF sampling on a
// broad lobe under a small light); MIS stays within a small factor of the
// better one in each and has by far the lowest variance over both.
#include "../support/gltf_builder.hpp"
#include "../support/strategy_comparison.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

using namespace pm::detail;

namespace {

struct Config {
    const char* name;
    float roughness;
    float half_size; // of the square light
};

// Per-pixel mean and variance of the specular layer (where glossy direct light lands) for each strategy.
std::vector<pm::test::Moments> estimate(const Config& c, GlossyStrategy strategy, int n) {
    pm::test::GltfBuilder b;
    b.quad({-4, -4, 0}, {4, -4, 0}, {4, 4, 0}, {-4, 4, 0}, b.mirror(glm::vec3(0.9f), c.roughness));
    const float h = c.half_size;
    // Facing down (-z): CCW seen from below.
    b.quad({0.5f - h, -h, 1}, {0.5f - h, h, 1}, {0.5f + h, h, 1}, {0.5f + h, -h, 1},
           b.emissive(glm::vec3(1.0f / (4 * h * h))));
    b.camera({-0.5f, 0, 1}, {0, 0, 0, 1}, 0.8f);
    const auto scene = b.load();
    const pm::test::DirectOnlyIntegrator rig(*scene, strategy);
    const Integrator& integrator = rig.integrator;
    std::vector<pm::test::Moments> out;
    ComponentClock clock;
    // Pixels along the plane through the mirror point (0, 0, 0) and beyond.
    for (float x : {-0.3f, -0.1f, 0.0f, 0.1f, 0.3f}) {
        const glm::vec3 eye(-0.5f, 0.0f, 1.0f);
        const Ray ray{eye, glm::normalize(glm::vec3(x, 0.05f, 0.0f) - eye)};
        out.push_back(pm::test::moments_of(n, [&](int i) {
            Rng rng(11, RngDomain::tests, std::uint64_t(i));
            const LayerSample ls = integrator.sample(ray, rng, clock);
            return double(ls[pm::Layer::specular].x + ls[pm::Layer::direct].x);
        }));
    }
    return out;
}

} // namespace

TEST(GlossyMis, StrategiesAgreeAndMisHasTheLowestVariance) {
    constexpr int n = 20'000;
    const Config configs[] = {{"sharp lobe, large light", 0.15f, 0.4f}, {"broad lobe, small light", 0.6f, 0.05f}};
    double total_light = 0.0, total_bsdf = 0.0, total_mis = 0.0;
    for (const Config& c : configs) {
        const auto light = estimate(c, GlossyStrategy::light, n);
        const auto bsdf = estimate(c, GlossyStrategy::bsdf, n);
        const auto mis = estimate(c, GlossyStrategy::mis, n);
        const auto [v_light, v_bsdf, v_mis] = pm::test::compare_strategies(c.name, light, bsdf, mis, n);
        EXPECT_LE(v_mis, 3.0 * std::min(v_light, v_bsdf)) << c.name;
        EXPECT_GT(v_mis, 0.0);
        total_light += v_light;
        total_bsdf += v_bsdf;
        total_mis += v_mis;
    }
    EXPECT_LT(total_mis, 0.1 * std::min(total_light, total_bsdf));
}
