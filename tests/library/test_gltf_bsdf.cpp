// The glTF BSDF against the spec's formulas, integrated numerically here:
// each lobe's directional albedo (which drives the d/s/t roulette), d+s+t <= 1,
// the samplers' densities (chi-square) and their weights' means.
#include "../support/chi2.hpp"
#include "sampling/rng.hpp"
#include "shading/ggx_albedo.hpp"
#include "shading/gltf_bsdf.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

using namespace pm::detail;

namespace {

constexpr double kPiD = 3.14159265358979323846;

Surface flat_surface(const ShadingParams& p, bool front = true) {
    Surface s;
    s.p = glm::vec3(0.0f);
    s.ng = s.ns = {0, 0, 1};
    s.front = front;
    s.params = p;
    return s;
}

// Travel direction of a ray arriving at cos(theta) = mu on the front side.
glm::vec3 arriving(float mu, bool front = true) {
    return {-std::sqrt(std::max(0.0f, 1.0f - mu * mu)), 0.0f, front ? -mu : mu};
}

ShadingParams params(glm::vec3 base, float metallic, float roughness, float specular = 1.0f, float ior = 1.5f,
                     float transmission = 0.0f) {
    ShadingParams p;
    p.base_color = base;
    p.metallic = metallic;
    p.roughness = roughness;
    p.specular_factor = specular;
    p.ior = ior;
    p.transmission = transmission;
    return p;
}

// The glTF spec's specular BRDF, written out independently of the renderer:
// F(VdotH) D(NdotH) V(NdotL, NdotV) with V the height-correlated Smith term
// V = 0.5 / (NdotL sqrt(NdotV^2 (1 - a^2) + a^2) + NdotV sqrt(NdotL^2 (1 - a^2) + a^2)).
glm::dvec3 spec_brdf_cos(const ShadingParams& p, const glm::dvec3& v, const glm::dvec3& l) {
    if (l.z <= 0.0) return glm::dvec3(0.0);
    const glm::dvec3 h = glm::normalize(v + l);
    const double a = double(p.roughness) * p.roughness, a2 = a * a;
    const double nh = h.z, t = nh * nh * (a2 - 1.0) + 1.0;
    const double d = a2 / (kPiD * t * t);
    const double vis = 0.5 / (l.z * std::sqrt(v.z * v.z * (1 - a2) + a2) + v.z * std::sqrt(l.z * l.z * (1 - a2) + a2));
    const double x = std::pow(1.0 - std::clamp(glm::dot(v, h), 0.0, 1.0), 5.0);
    const glm::dvec3 bc(p.base_color);
    const glm::dvec3 metal = bc + (1.0 - bc) * x;
    const double r = (p.ior - 1.0) / (p.ior + 1.0);
    const glm::dvec3 f0 = glm::min(glm::dvec3(r * r) * glm::dvec3(p.specular_color), glm::dvec3(1.0));
    const glm::dvec3 layer = double(p.specular_factor) * (f0 + (1.0 - f0) * x);
    const double m = p.metallic;
    const glm::dvec3 f = m * metal + (1.0 - m) * layer;
    return f * d * vis * l.z;
}

// Midpoint quadrature over the hemisphere in (cos theta, phi), refined where the lobe is narrow.
template <class F>
glm::dvec3 integrate_hemisphere(F f, int n_mu = 600, int n_phi = 600) {
    glm::dvec3 sum(0.0);
    for (int i = 0; i < n_mu; ++i) {
        // cos theta = 1 - u^2 concentrates nodes near the pole, where glossy lobes peak.
        const double u0 = double(i) / n_mu, u1 = double(i + 1) / n_mu, u = 0.5 * (u0 + u1);
        const double mu = 1.0 - u * u, dmu = u1 * u1 - u0 * u0;
        const double sin_t = std::sqrt(std::max(0.0, 1.0 - mu * mu));
        for (int j = 0; j < n_phi; ++j) {
            const double phi = 2.0 * kPiD * (j + 0.5) / n_phi;
            sum += f(glm::dvec3(sin_t * std::cos(phi), sin_t * std::sin(phi), mu)) * (dmu * 2.0 * kPiD / n_phi);
        }
    }
    return sum;
}

double max3(const glm::dvec3& v) { return std::max(v.x, std::max(v.y, v.z)); }

} // namespace

TEST(GltfBsdf, GlossyAlbedoMatchesTheSpecFormulaIntegrated) {
    // Table-driven albedo (what the roulette uses) and the renderer's own
    // eval_glossy, both against the spec's F D V integrated over the hemisphere.
    struct Case {
        const char* name;
        ShadingParams p;
    };
    const Case cases[] = {
        {"gold r0.3", params({1.0f, 0.78f, 0.34f}, 1.0f, 0.3f)},
        {"gold r0.6", params({1.0f, 0.78f, 0.34f}, 1.0f, 0.6f)},
        {"white metal r1", params(glm::vec3(1.0f), 1.0f, 1.0f)},
        {"dielectric r0.5", params(glm::vec3(0.8f), 0.0f, 0.5f)},
        {"half metal r0.4 ior 2", params({0.9f, 0.5f, 0.2f}, 0.5f, 0.4f, 0.7f, 2.0f)},
    };
    std::printf("%-22s %5s %10s %10s %10s\n", "case", "mu", "albedo.s", "integral", "eval int");
    for (const Case& c : cases)
        for (float mu : {0.15f, 0.4f, 0.7f, 0.95f}) {
            const Surface s = flat_surface(c.p);
            const GltfBsdf bsdf(s, arriving(mu));
            const glm::dvec3 v(std::sqrt(1.0 - double(mu) * mu), 0.0, mu);
            const glm::dvec3 spec = integrate_hemisphere([&](const glm::dvec3& l) { return spec_brdf_cos(c.p, v, l); });
            const glm::dvec3 ours = integrate_hemisphere([&](const glm::dvec3& l) {
                return glm::dvec3(bsdf.eval_glossy(glm::vec3(l)));
            });
            std::printf("%-22s %5.2f %10.4f %10.4f %10.4f\n", c.name, mu, bsdf.albedo().s.x, spec.x, ours.x);
            for (int ch = 0; ch < 3; ++ch) {
                EXPECT_NEAR(ours[ch], spec[ch], 0.003 + 0.005 * spec[ch]) << c.name << " mu " << mu << " ch " << ch;
                EXPECT_NEAR(bsdf.albedo().s[ch], spec[ch], 0.004 + 0.01 * spec[ch]) << c.name << " mu " << mu;
            }
        }
}

TEST(GltfBsdf, DiffuseAlbedoMatchesItsIntegral) {
    // The reciprocal base scaling integrates to kd baseColor (1 - A(mu_o)),
    // which is what the roulette uses; specularFactor 0 is plain Lambert.
    for (float sf : {0.0f, 0.5f, 1.0f})
        for (float rough : {0.0f, 0.3f, 0.8f})
            for (float mu : {0.1f, 0.5f, 0.9f}) {
                const ShadingParams p = params({0.8f, 0.4f, 0.2f}, 0.0f, rough, sf);
                const GltfBsdf bsdf(flat_surface(p), arriving(mu));
                const glm::dvec3 in = integrate_hemisphere(
                    [&](const glm::dvec3& l) { return glm::dvec3(bsdf.eval_diffuse(glm::vec3(l))); }, 200, 64);
                for (int ch = 0; ch < 3; ++ch)
                    EXPECT_NEAR(bsdf.albedo().d[ch], in[ch], 2e-3 + 2e-3 * in[ch])
                        << "sf " << sf << " rough " << rough << " mu " << mu;
                if (sf == 0.0f) EXPECT_NEAR(bsdf.albedo().d.x, 0.8f, 1e-6f);
            }
}

TEST(GltfBsdf, LobesNeverSumAboveOneAtAnyAngle) {
    double worst = 0.0;
    int checked = 0;
    for (float metallic : {0.0f, 0.5f, 1.0f})
        for (float rough : {0.0f, 0.05f, 0.3f, 1.0f})
            for (float sf : {0.0f, 0.5f, 1.0f})
                for (float ior : {1.0f, 1.5f, 3.0f})
                    for (float tr : {0.0f, 0.5f, 1.0f})
                        for (float bc : {0.2f, 1.0f})
                            for (bool front : {true, false})
                                for (bool thin : {true, false})
                                    for (int i = 0; i <= 64; ++i) {
                                        ShadingParams p = params(glm::vec3(bc), metallic, rough, sf, ior, tr);
                                        p.thin_walled = thin;
                                        const float mu = std::max(1e-3f, float(i) / 64.0f);
                                        const GltfBsdf bsdf(flat_surface(p, front), arriving(mu, front));
                                        const LobeAlbedo& a = bsdf.albedo();
                                        for (int ch = 0; ch < 3; ++ch) {
                                            ASSERT_GE(std::min({a.d[ch], a.s[ch], a.t[ch]}), 0.0f);
                                            const double sum = double(a.d[ch]) + a.s[ch] + a.t[ch];
                                            worst = std::max(worst, sum);
                                            ASSERT_LE(sum, 1.0 + 2e-3)
                                                << "metallic " << metallic << " rough " << rough << " sf " << sf
                                                << " ior " << ior << " t " << tr << " bc " << bc << " front "
                                                << front << " thin " << thin << " mu " << mu;
                                        }
                                        ++checked;
                                    }
    std::printf("max d+s+t over %d cases: %.5f\n", checked, worst);
}

TEST(GltfBsdf, SampleWeightsAverageToTheAlbedo) {
    // E[f cos / pdf] of each sampler equals the albedo the roulette uses, so
    // maps and gather choose and carry the same energy.
    for (bool ms : {false, true})
        for (float rough : {0.1f, 0.3f, 0.7f, 1.0f})
            for (float mu : {0.2f, 0.6f, 0.95f}) {
                const ShadingParams p = params({0.9f, 0.6f, 0.3f}, 0.6f, rough, 1.0f);
                const GltfBsdf bsdf(flat_surface(p), arriving(mu), BsdfOptions{ms});
                Rng rng(3, RngDomain::tests, std::uint64_t(rough * 100) * 1000 + std::uint64_t(mu * 100) + ms);
                constexpr int n = 100'000;
                glm::dvec3 s(0.0), d(0.0);
                for (int i = 0; i < n; ++i) {
                    const BsdfSample a = bsdf.sample_specular({rng.uniform(), rng.uniform()}, rng.uniform());
                    if (a.ok) s += glm::dvec3(a.weight);
                    const BsdfSample b = bsdf.sample_diffuse({rng.uniform(), rng.uniform()});
                    if (b.ok) d += glm::dvec3(b.weight);
                }
                s /= n;
                d /= n;
                for (int ch = 0; ch < 3; ++ch) {
                    EXPECT_NEAR(s[ch], bsdf.albedo().s[ch], 0.01 + 0.01 * s[ch]) << "ms " << ms << " r " << rough << " mu " << mu;
                    EXPECT_NEAR(d[ch], bsdf.albedo().d[ch], 0.005) << "r " << rough << " mu " << mu;
                }
            }
}

TEST(GltfBsdf, GlossySamplerMatchesItsPdf) {
    // Chi-square of sample_specular against pdf_glossy over (cos theta, phi) bins.
    constexpr int kMu = 10, kPhi = 20, n = 200'000;
    int tests = 0;
    const double alpha = pm::test::sidak_alpha(12);
    for (bool ms : {false, true})
        for (float rough : {0.3f, 0.6f, 1.0f})
            for (float mu : {0.3f, 0.9f}) {
                ++tests;
                const ShadingParams p = params(glm::vec3(0.9f), 1.0f, rough);
                const GltfBsdf bsdf(flat_surface(p), arriving(mu), BsdfOptions{ms});
                std::vector<double> obs(kMu * kPhi, 0.0), exp(kMu * kPhi, 0.0);
                Rng rng(5, RngDomain::tests, std::uint64_t(tests));
                for (int i = 0; i < n; ++i) {
                    const BsdfSample a = bsdf.sample_specular({rng.uniform(), rng.uniform()}, rng.uniform());
                    if (!a.ok) continue;
                    const int bi = std::min(kMu - 1, int(a.wi.z * kMu));
                    double phi = std::atan2(a.wi.y, a.wi.x);
                    if (phi < 0) phi += 2 * kPiD;
                    const int bj = std::min(kPhi - 1, int(phi / (2 * kPiD) * kPhi));
                    obs[bi * kPhi + bj] += 1.0;
                }
                // Expected counts: the pdf integrated over each bin (sub-sampled midpoints).
                constexpr int sub = 40; // the lobe varies within a bin: integrate it finely
                for (int bi = 0; bi < kMu; ++bi)
                    for (int bj = 0; bj < kPhi; ++bj) {
                        double acc = 0.0;
                        for (int a = 0; a < sub; ++a)
                            for (int b = 0; b < sub; ++b) {
                                const double z = (bi + (a + 0.5) / sub) / kMu;
                                const double phi = 2 * kPiD * (bj + (b + 0.5) / sub) / kPhi;
                                const double st = std::sqrt(1 - z * z);
                                acc += bsdf.pdf_glossy(glm::vec3(st * std::cos(phi), st * std::sin(phi), z));
                            }
                        exp[bi * kPhi + bj] = acc / (sub * sub) * (1.0 / kMu) * (2 * kPiD / kPhi) * n;
                    }
                const auto r = pm::test::chi2_test(obs, exp);
                EXPECT_GT(r.p_value, alpha) << "ms " << ms << " rough " << rough << " mu " << mu << "\n" << r.table;
            }
}

TEST(GltfBsdf, KullaContyRestoresTheEnergyOfAWhiteRoughMetal) {
    // A white conductor reflects everything; single-scattering GGX loses energy
    // with roughness, the compensation restores it at every angle.
    std::printf("%6s %6s %12s %12s\n", "rough", "mu", "single", "compensated");
    for (float rough : {0.25f, 0.5f, 0.75f, 1.0f})
        for (float mu : {0.1f, 0.5f, 1.0f}) {
            const ShadingParams p = params(glm::vec3(1.0f), 1.0f, rough);
            const float single = GltfBsdf(flat_surface(p), arriving(mu)).albedo().s.x;
            const float multi = GltfBsdf(flat_surface(p), arriving(mu), BsdfOptions{true}).albedo().s.x;
            std::printf("%6.2f %6.2f %12.4f %12.4f\n", rough, mu, single, multi);
            EXPECT_NEAR(multi, 1.0f, 0.01f) << "rough " << rough << " mu " << mu;
            EXPECT_LE(single, 1.0f + 1e-3f);
        }
    // At roughness 1 single scattering loses a large part (the issue measured ~39 % at grazing).
    EXPECT_LT(GltfBsdf(flat_surface(params(glm::vec3(1.0f), 1.0f, 1.0f)), arriving(0.2f)).albedo().s.x, 0.8f);
}
