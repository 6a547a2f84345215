#include "ggx_albedo.hpp"

#include "ggx.hpp"
#include "../sampling/warps.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace pm::detail {

namespace {

constexpr int kN = 32;       // grid nodes in mu and in roughness
constexpr int kStrata = 32;  // kStrata^2 stratified samples per node

float node(int i) { return std::max(float(i) / float(kN - 1), 1e-3f); }

glm::vec3 wo_of(float mu) { return {std::sqrt(std::max(0.0f, 1.0f - mu * mu)), 0.0f, mu}; }

struct Tables {
    std::array<float, kN * kN> e{}, ex{};
    std::array<float, kN> avg{}, avg_x{};

    // 2 int f(mu) mu dmu by the trapezoid rule over the nodes.
    static float cosine_mean(const float* f) {
        double s = 0.0;
        for (int mi = 0; mi + 1 < kN; ++mi) {
            const double m0 = double(mi) / (kN - 1), m1 = double(mi + 1) / (kN - 1);
            s += 0.5 * (f[mi] * m0 + f[mi + 1] * m1) * (m1 - m0);
        }
        return float(2.0 * s);
    }

    Tables() {
        for (int ri = 0; ri < kN; ++ri) {
            const float r = float(ri) / float(kN - 1);
            const float alpha = std::max(r * r, 1e-4f);
            for (int mi = 0; mi < kN; ++mi) {
                const glm::vec3 wo = wo_of(node(mi));
                // Visible-normal sampling: the estimator of E is G2/G1, of Ex x G2/G1.
                double se = 0.0, sx = 0.0;
                for (int a = 0; a < kStrata; ++a)
                    for (int b = 0; b < kStrata; ++b) {
                        const glm::vec2 u((a + 0.5f) / kStrata, (b + 0.5f) / kStrata);
                        glm::vec3 wi, h;
                        const float w = ggx_sample_reflection(wo, alpha, u, wi, &h);
                        if (!(w > 0.0f)) continue;
                        const float x = std::pow(1.0f - std::clamp(glm::dot(wo, h), 0.0f, 1.0f), 5.0f);
                        se += w;
                        sx += w * x;
                    }
                e[ri * kN + mi] = float(se / (kStrata * kStrata));
                ex[ri * kN + mi] = float(sx / (kStrata * kStrata));
            }
            avg[ri] = cosine_mean(&e[ri * kN]);
            avg_x[ri] = cosine_mean(&ex[ri * kN]);
        }
    }
};

const Tables& tables() {
    static const Tables t; // thread-safe one-time initialisation
    return t;
}

// Position of v in [0, 1] on the kN-node grid: lower index and fraction.
void locate(float v, int& i, float& f) {
    const float x = std::clamp(v, 0.0f, 1.0f) * float(kN - 1);
    i = std::min(int(x), kN - 2);
    f = x - float(i);
}

float lerp1(const std::array<float, kN>& t, float v) {
    int i;
    float f;
    locate(v, i, f);
    return t[i] * (1.0f - f) + t[i + 1] * f;
}

float lerp2(const std::array<float, kN * kN>& t, float mu, float r) {
    int mi, ri;
    float mf, rf;
    locate(mu, mi, mf);
    locate(r, ri, rf);
    const float a = t[ri * kN + mi] * (1.0f - mf) + t[ri * kN + mi + 1] * mf;
    const float b = t[(ri + 1) * kN + mi] * (1.0f - mf) + t[(ri + 1) * kN + mi + 1] * mf;
    return a * (1.0f - rf) + b * rf;
}

} // namespace

GgxAlbedo ggx_albedo(float mu, float roughness) {
    const Tables& t = tables();
    return {lerp2(t.e, mu, roughness), lerp2(t.ex, mu, roughness)};
}

GgxAlbedo ggx_average_albedo(float roughness) {
    const Tables& t = tables();
    return {lerp1(t.avg, roughness), lerp1(t.avg_x, roughness)};
}

} // namespace pm::detail
