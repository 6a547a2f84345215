// Chi-square tests of every sampler the renderer uses.
#include "../support/chi2.hpp"
#include "../support/gltf_builder.hpp"

#include "sampling/multi_jitter.hpp"
#include "sampling/rng.hpp"
#include "sampling/warps.hpp"
#include "scene/light_sampling.hpp"
#include "scene/scene_data.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <vector>

using namespace pm;
using namespace pm::detail;
using pm::test::chi2_test;

namespace {

constexpr int kSamples = 200'000;
constexpr int kTests = 7; // chi-square tests in this file, for the Sidak correction
const double kAlpha = pm::test::sidak_alpha(kTests);

// Histogram over (a, phi) cells where `a` is a coordinate in [0, 1) that the
// density makes uniform, and phi the azimuth; expected counts are uniform.
void expect_uniform_in(std::function<std::pair<double, double>(Rng&)> sample, const char* what) {
    constexpr int na = 10, nphi = 20;
    std::vector<double> obs(na * nphi, 0.0), exp(na * nphi, double(kSamples) / (na * nphi));
    Rng rng(7, RngDomain::tests, std::hash<std::string>{}(what));
    for (int i = 0; i < kSamples; ++i) {
        const auto [a, phi] = sample(rng);
        const int ia = std::clamp(int(a * na), 0, na - 1);
        const int ip = std::clamp(int(phi / (2.0 * M_PI) * nphi), 0, nphi - 1);
        obs[std::size_t(ia * nphi + ip)] += 1.0;
    }
    const auto r = chi2_test(obs, exp);
    EXPECT_GT(r.p_value, kAlpha) << what << ": chi2 " << r.statistic << " dof " << r.dof << "\n" << r.table;
}

double azimuth(const glm::vec3& d) {
    double phi = std::atan2(double(d.y), double(d.x));
    return phi < 0 ? phi + 2.0 * M_PI : phi;
}

} // namespace

TEST(Sampling, SphereRejectionIsUniformOverTheSphere) {
    expect_uniform_in([](Rng& rng) {
        const glm::vec3 d = sample_sphere_rejection(rng);
        EXPECT_NEAR(glm::length(d), 1.0f, 1e-5f);
        return std::pair{0.5 * (double(d.z) + 1.0), azimuth(d)};
    }, "sphere");
}

TEST(Sampling, CosineHemisphereHasCosineDensity) {
    // P(cos theta <= c) = c^2 for a cosine density, so cos^2 theta is uniform.
    expect_uniform_in([](Rng& rng) {
        const glm::vec3 d = square_to_cosine_hemisphere({rng.uniform(), rng.uniform()});
        EXPECT_GE(d.z, 0.0f);
        return std::pair{double(d.z) * double(d.z), azimuth(d)};
    }, "cosine");
}

TEST(Sampling, ConeIsUniformWithinItsAngle) {
    const float cos_max = std::cos(0.6f);
    expect_uniform_in([cos_max](Rng& rng) {
        const glm::vec3 d = square_to_uniform_cone({rng.uniform(), rng.uniform()}, cos_max);
        EXPECT_GE(d.z, cos_max - 1e-6f);
        return std::pair{(1.0 - double(d.z)) / (1.0 - double(cos_max)), azimuth(d)};
    }, "cone");
}

TEST(Sampling, TriangleIsUniformByArea) {
    // 4^3 congruent sub-triangles of equal area by recursive midpoint subdivision.
    constexpr int levels = 3, cells = 64;
    std::vector<double> obs(cells, 0.0), exp(cells, double(kSamples) / cells);
    Rng rng(3, RngDomain::tests, 11);
    for (int i = 0; i < kSamples; ++i) {
        glm::vec2 b = square_to_triangle({rng.uniform(), rng.uniform()});
        int cell = 0;
        for (int l = 0; l < levels; ++l) {
            float u = b.x, v = b.y;
            int child;
            if (u >= 0.5f) { child = 0; u = 2 * u - 1; v = 2 * v; }
            else if (v >= 0.5f) { child = 1; u = 2 * u; v = 2 * v - 1; }
            else if (u + v <= 0.5f) { child = 2; u = 2 * u; v = 2 * v; }
            else { child = 3; const float nu = 1 - 2 * u, nv = 1 - 2 * v; u = nu; v = nv; }
            cell = cell * 4 + child;
            b = {u, v};
        }
        obs[std::size_t(cell)] += 1.0;
    }
    const auto r = chi2_test(obs, exp);
    EXPECT_GT(r.p_value, kAlpha) << r.table;
}

TEST(Sampling, AreaLightEmitsByAreaWithCosineDirections) {
    // Two emitting quads in one mesh, areas 1 and 3: points split 1:3, directions cosine about +Y.
    test::GltfBuilder b;
    const int e = b.emissive(glm::vec3(1.0f));
    b.mesh({{0, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 0, 0}, {2, 0, 0}, {2, 0, 1}, {5, 0, 1}, {5, 0, 0}},
           {0, 1, 2, 0, 2, 3, 4, 5, 6, 4, 6, 7}, e);
    const auto scene = b.load();
    const SceneData& sd = scene->data();
    ASSERT_EQ(sd.lights.size(), 1u);
    EXPECT_NEAR(sd.lights[0].area, 4.0f, 1e-5f);
    EXPECT_NEAR(sd.lights[0].power.x, float(M_PI) * 4.0f, 1e-4f); // one-sided: pi L A

    double small = 0.0;
    std::vector<double> obs(10, 0.0), exp(10, double(kSamples) / 10);
    for (int i = 0; i < kSamples; ++i) {
        Rng rng(5, RngDomain::tests, std::uint64_t(i));
        const EmittedRay r = sample_emission(sd, 0, rng);
        small += r.origin.x < 1.5f ? 1.0 : 0.0;
        EXPECT_GT(r.dir.y, 0.0f);
        obs[std::size_t(std::min(9, int(r.dir.y * r.dir.y * 10)))] += 1.0;
    }
    const double p = 0.25, sigma = std::sqrt(p * (1 - p) / kSamples);
    EXPECT_NEAR(small / kSamples, p, 5 * sigma);
    const auto r = chi2_test(obs, exp);
    EXPECT_GT(r.p_value, kAlpha) << r.table;
}

TEST(Sampling, SpotLightFollowsTheGltfFalloff) {
    test::GltfBuilder b;
    b.quad({-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1}, b.diffuse(glm::vec3(0.5f)));
    const float inner = 0.3f, outer = 0.7f;
    b.spot_light({0, 0, 0}, {0, 0, 0, 1}, 10.0f, inner, outer);
    const auto scene = b.load();
    const SceneData& sd = scene->data();
    ASSERT_EQ(sd.lights.size(), 1u);
    const Light& l = sd.lights[0];
    // Bins in cos(theta) over [cos outer, 1]; expected mass = integral of the falloff.
    constexpr int bins = 20;
    std::vector<double> obs(bins, 0.0), exp(bins, 0.0);
    const double lo = l.cos_outer;
    double total = 0.0;
    for (int i = 0; i < bins; ++i) {
        double m = 0.0;
        for (int s = 0; s < 200; ++s) {
            const double c = lo + (1.0 - lo) * (i + (s + 0.5) / 200.0) / bins;
            m += spot_falloff(l, float(c));
        }
        exp[std::size_t(i)] = m;
        total += m;
    }
    for (double& e : exp) e *= kSamples / total;
    for (int i = 0; i < kSamples; ++i) {
        Rng rng(9, RngDomain::tests, std::uint64_t(i));
        const EmittedRay r = sample_emission(sd, 0, rng);
        const double c = glm::dot(r.dir, l.direction);
        obs[std::size_t(std::clamp(int((c - lo) / (1.0 - lo) * bins), 0, bins - 1))] += 1.0;
    }
    const auto r = chi2_test(obs, exp);
    EXPECT_GT(r.p_value, kAlpha) << r.table;
    // The spot's power is the exact integral of intensity x falloff over the cone.
    const double integral = 2.0 * M_PI * (1.0 - lo) * total / (bins * 200.0) * 10.0;
    EXPECT_NEAR(l.power.x, integral, 1e-3 * integral);
}

TEST(Sampling, DirectionalLightCoversTheSceneUniformly) {
    test::GltfBuilder b;
    b.quad({-2, 0, -2}, {-2, 0, 2}, {2, 0, 2}, {2, 0, -2}, b.diffuse(glm::vec3(0.5f)));
    b.directional_light(test::look_rotation({0, -1, 0}), 2.0f);
    const auto scene = b.load();
    const SceneData& sd = scene->data();
    // Photons are uniform over a disk wider than the scene: the fraction that
    // lands on the 4x4 floor equals its share of the disk's area.
    const float radius = 0.5f * sd.bounds.diagonal() * 1.001f;
    int hits = 0;
    const int n = 50'000;
    for (int i = 0; i < n; ++i) {
        Rng rng(2, RngDomain::tests, std::uint64_t(i));
        const EmittedRay r = sample_emission(sd, 0, rng);
        EXPECT_NEAR(r.dir.y, -1.0f, 1e-5f);
        hits += sd.bvh->intersect(Ray{r.origin, r.dir}).valid() ? 1 : 0;
    }
    const double p = 16.0 / (M_PI * radius * radius), sigma = std::sqrt(p * (1 - p) / n);
    EXPECT_NEAR(double(hits) / n, p, 5 * sigma);
}

// Correlated multi-jitter: one point per cell of the m x k grid and per thin row
// and column of the n x n grid, for any pattern (a prime n: one per thin row/column).
TEST(MultiJitter, OnePointPerCellPerThinRowAndPerThinColumn) {
    pm::detail::Rng rng(7, pm::detail::RngDomain::tests, 0);
    for (int n : {4, 16, 36, 12, 17}) {
        for (std::uint32_t pattern : {1u, 0xdeadbeefu, 12345u}) {
            int m = int(std::sqrt(float(n)));
            while (m > 1 && n % m != 0) --m;
            const int k = n / m;
            std::vector<int> rows(n, 0), cols(n, 0), cells(n, 0);
            for (int s = 0; s < n; ++s) {
                const glm::vec2 p = pm::detail::multi_jitter(s, n, pattern, {rng.uniform(), rng.uniform()});
                ASSERT_TRUE(p.x >= 0.0f && p.x < 1.0f && p.y >= 0.0f && p.y < 1.0f);
                ++cols[std::min(n - 1, int(p.x * float(n)))];
                ++rows[std::min(n - 1, int(p.y * float(n)))];
                ++cells[std::min(k - 1, int(p.y * float(k))) * m + std::min(m - 1, int(p.x * float(m)))];
            }
            for (int i = 0; i < n; ++i) {
                EXPECT_EQ(rows[i], 1) << "n " << n << " thin row " << i;
                EXPECT_EQ(cols[i], 1) << "n " << n << " thin column " << i;
                EXPECT_EQ(cells[i], 1) << "n " << n << " cell " << i;
            }
        }
    }
}
