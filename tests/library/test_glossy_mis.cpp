// Direct light on a glossy plane under a small area light, estimated three
// ways: next-event estimation only, BSDF sampling only, and both combined by
// MIS (power heuristic). All three must agree in the mean (nothing counted
// twice or missed). Each single strategy fails badly in one configuration
// (light sampling on a sharp lobe under a large light, BSDF sampling on a
// broad lobe under a small light); MIS stays within a small factor of the
// better one in each and has by far the lowest variance over both.
#include "../support/gltf_builder.hpp"
#include "render/integrator.hpp"
#include <photonmap/photon_maps.hpp>
#include <photonmap/scene.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

using namespace pm::detail;

namespace {

struct Moments {
    double mean = 0.0, var = 0.0;
};

struct Config {
    const char* name;
    float roughness;
    float half_size; // of the square light
};

// Per-pixel mean and variance of the specular layer (where glossy direct light lands) for each strategy.
std::vector<Moments> estimate(const Config& c, GlossyStrategy strategy, int n) {
    pm::test::GltfBuilder b;
    b.quad({-4, -4, 0}, {4, -4, 0}, {4, 4, 0}, {-4, 4, 0}, b.mirror(glm::vec3(0.9f), c.roughness));
    const float h = c.half_size;
    // Facing down (-z): CCW seen from below.
    b.quad({0.5f - h, -h, 1}, {0.5f - h, h, 1}, {0.5f + h, h, 1}, {0.5f + h, -h, 1},
           b.emissive(glm::vec3(1.0f / (4 * h * h))));
    b.camera({-0.5f, 0, 1}, {0, 0, 0, 1}, 0.8f);
    const auto scene = b.load();
    pm::PhotonSettings ps;
    ps.global_map = pm::Toggle::off;
    ps.caustics = pm::Toggle::off;
    const auto maps = pm::PhotonMaps::build(*scene, ps);
    pm::RenderSettings rs;
    rs.glossy_samples = 1;
    rs.area_samples = 1;
    RenderPlan plan;
    for (pm::Layer l : {pm::Layer::direct, pm::Layer::specular, pm::Layer::emitted}) plan.plan(l);
    const Integrator integrator(scene->data(), maps->data(), rs, plan, IntegratorOptions{strategy});
    std::vector<Moments> out;
    ComponentClock clock;
    // Pixels along the plane through the mirror point (0, 0, 0) and beyond.
    for (float x : {-0.3f, -0.1f, 0.0f, 0.1f, 0.3f}) {
        const glm::vec3 eye(-0.5f, 0.0f, 1.0f);
        const Ray ray{eye, glm::normalize(glm::vec3(x, 0.05f, 0.0f) - eye)};
        double s = 0.0, s2 = 0.0;
        for (int i = 0; i < n; ++i) {
            Rng rng(11, RngDomain::tests, std::uint64_t(i));
            const LayerSample ls = integrator.sample(ray, rng, clock);
            const double v = ls[pm::Layer::specular].x + ls[pm::Layer::direct].x;
            s += v;
            s2 += v * v;
        }
        Moments m;
        m.mean = s / n;
        m.var = std::max(0.0, s2 / n - m.mean * m.mean);
        out.push_back(m);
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
        double v_light = 0.0, v_bsdf = 0.0, v_mis = 0.0;
        for (std::size_t i = 0; i < mis.size(); ++i) {
            std::printf("%-26s px %zu  light %.4f (var %.4g)  bsdf %.4f (var %.4g)  mis %.4f (var %.4g)\n", c.name, i,
                        light[i].mean, light[i].var, bsdf[i].mean, bsdf[i].var, mis[i].mean, mis[i].var);
            const double se = std::sqrt((light[i].var + bsdf[i].var + mis[i].var) / n);
            EXPECT_NEAR(light[i].mean, mis[i].mean, 5 * se + 1e-6) << c.name << " pixel " << i;
            EXPECT_NEAR(bsdf[i].mean, mis[i].mean, 5 * se + 1e-6) << c.name << " pixel " << i;
            v_light += light[i].var;
            v_bsdf += bsdf[i].var;
            v_mis += mis[i].var;
        }
        std::printf("%-26s summed variance: light %.4g  bsdf %.4g  mis %.4g\n", c.name, v_light, v_bsdf, v_mis);
        EXPECT_LE(v_mis, 3.0 * std::min(v_light, v_bsdf)) << c.name;
        EXPECT_GT(v_mis, 0.0);
        total_light += v_light;
        total_bsdf += v_bsdf;
        total_mis += v_mis;
    }
    EXPECT_LT(total_mis, 0.1 * std::min(total_light, total_bsdf));
}
