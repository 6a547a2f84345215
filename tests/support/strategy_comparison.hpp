#pragma once
// Light sampling, BSDF sampling and their MIS combination estimate the same
// pixels; this gathers each strategy's per-pixel mean and variance, checks
// that the three agree in the mean (nothing counted twice or missed) and
// sums each strategy's variance for the caller's bounds.
#include "render/integrator.hpp"
#include <photonmap/photon_maps.hpp>
#include <photonmap/scene.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

namespace pm::test {

// A scene's direct light and specular paths alone (no photon maps), one light
// sample and one lobe sample per vertex, by the given glossy strategy.
struct DirectOnlyIntegrator {
    std::shared_ptr<const PhotonMaps> maps;
    detail::Integrator integrator;

    DirectOnlyIntegrator(const Scene& scene, detail::GlossyStrategy strategy)
        : maps(PhotonMaps::build(scene, no_maps())), integrator(scene.data(), maps->data(), one_sample(), plan(),
                                                                   detail::IntegratorOptions{strategy}) {}

private:
    static PhotonSettings no_maps() {
        PhotonSettings ps;
        ps.global_map = Toggle::off;
        ps.caustics = Toggle::off;
        return ps;
    }
    static RenderSettings one_sample() {
        RenderSettings rs;
        rs.glossy_samples = 1;
        rs.area_samples = 1;
        return rs;
    }
    static detail::RenderPlan plan() {
        detail::RenderPlan p;
        for (Layer l : {Layer::direct, Layer::specular, Layer::emitted}) p.plan(l);
        return p;
    }
};

struct Moments {
    double mean = 0.0, var = 0.0;
};

// n draws of sample(i) (i = 0 .. n-1).
template <class Sample>
Moments moments_of(int n, Sample sample) {
    double s = 0.0, s2 = 0.0;
    for (int i = 0; i < n; ++i) {
        const double v = sample(i);
        s += v;
        s2 += v * v;
    }
    Moments m;
    m.mean = s / n;
    m.var = std::max(0.0, s2 / n - m.mean * m.mean);
    return m;
}

struct StrategyVariances {
    double light = 0.0, bsdf = 0.0, mis = 0.0; // summed over the pixels
};

// Prints a row per pixel, expects the means to agree within 5 standard
// errors (n draws each) and returns the summed variances.
inline StrategyVariances compare_strategies(const char* name, const std::vector<Moments>& light,
                                            const std::vector<Moments>& bsdf, const std::vector<Moments>& mis, int n) {
    StrategyVariances v;
    for (std::size_t i = 0; i < mis.size(); ++i) {
        std::printf("%-28s px %zu  light %.4f (var %.4g)  bsdf %.4f (var %.4g)  mis %.4f (var %.4g)\n", name, i,
                    light[i].mean, light[i].var, bsdf[i].mean, bsdf[i].var, mis[i].mean, mis[i].var);
        const double se = std::sqrt((light[i].var + bsdf[i].var + mis[i].var) / n);
        EXPECT_NEAR(light[i].mean, mis[i].mean, 5 * se + 1e-6) << name << " pixel " << i;
        EXPECT_NEAR(bsdf[i].mean, mis[i].mean, 5 * se + 1e-6) << name << " pixel " << i;
        v.light += light[i].var;
        v.bsdf += bsdf[i].var;
        v.mis += mis[i].var;
    }
    std::printf("%-28s summed variance: light %.4g  bsdf %.4g  mis %.4g\n", name, v.light, v.bsdf, v.mis);
    return v;
}

} // namespace pm::test
