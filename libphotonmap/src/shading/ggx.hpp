#pragma once
// GGX (Trowbridge-Reitz) lobe sampled through its visible normals (Heitz 2018),
// so the sample weight G2/G1 never exceeds 1: glossy reflection cannot create energy.
#include "../sampling/warps.hpp"

#include <glm/geometric.hpp>
#include <cmath>

namespace pm::detail {

inline float ggx_lambda(const glm::vec3& w, float alpha) {
    const float cos2 = w.z * w.z;
    if (cos2 <= 0.0f) return INFINITY;
    const float tan2 = std::max(0.0f, 1.0f - cos2) / cos2;
    return 0.5f * (-1.0f + std::sqrt(1.0f + alpha * alpha * tan2));
}

// GGX normal distribution D(m) for a unit microfacet normal m (local frame).
inline float ggx_d(const glm::vec3& m, float alpha) {
    if (m.z <= 0.0f) return 0.0f;
    const float a2 = alpha * alpha;
    const float t = m.z * m.z * (a2 - 1.0f) + 1.0f;
    return a2 / (kPi * t * t);
}

inline float ggx_g1(const glm::vec3& w, float alpha) { return 1.0f / (1.0f + ggx_lambda(w, alpha)); }

// Height-correlated Smith masking-shadowing (Heitz 2014), the glTF spec's V term times 4 cos cos.
inline float ggx_g2(const glm::vec3& wo, const glm::vec3& wi, float alpha) {
    return 1.0f / (1.0f + ggx_lambda(wo, alpha) + ggx_lambda(wi, alpha));
}

// Density (solid angle of wi) of ggx_sample_reflection: D_wo(m) / (4 wo.m)
// = G1(wo) D(m) / (4 wo.z), with m the half vector.
inline float ggx_reflection_pdf(const glm::vec3& wo, const glm::vec3& wi, float alpha) {
    if (wo.z <= 0.0f || wi.z <= 0.0f) return 0.0f;
    const glm::vec3 m = glm::normalize(wo + wi);
    return ggx_g1(wo, alpha) * ggx_d(m, alpha) / (4.0f * wo.z);
}

// Samples a microfacet normal visible from wo (local frame, wo.z > 0).
inline glm::vec3 ggx_sample_visible_normal(const glm::vec3& wo, float alpha, glm::vec2 u) {
    const glm::vec3 vh = glm::normalize(glm::vec3(alpha * wo.x, alpha * wo.y, wo.z));
    const float len2 = vh.x * vh.x + vh.y * vh.y;
    const glm::vec3 t1 = len2 > 0.0f ? glm::vec3(-vh.y, vh.x, 0.0f) / std::sqrt(len2) : glm::vec3(1, 0, 0);
    const glm::vec3 t2 = glm::cross(vh, t1);
    const float r = std::sqrt(u.x);
    const float phi = 2.0f * kPi * u.y;
    const float p1 = r * std::cos(phi);
    float p2 = r * std::sin(phi);
    const float s = 0.5f * (1.0f + vh.z);
    p2 = (1.0f - s) * std::sqrt(std::max(0.0f, 1.0f - p1 * p1)) + s * p2;
    const glm::vec3 nh = p1 * t1 + p2 * t2 + std::sqrt(std::max(0.0f, 1.0f - p1 * p1 - p2 * p2)) * vh;
    return glm::normalize(glm::vec3(alpha * nh.x, alpha * nh.y, std::max(1e-6f, nh.z)));
}

// Reflects wo about a sampled visible normal. Returns the weight G2/G1 in
// [0, 1] (0 when the reflection goes below the surface) and writes wi.
inline float ggx_sample_reflection(const glm::vec3& wo, float alpha, glm::vec2 u, glm::vec3& wi,
                                   glm::vec3* half = nullptr) {
    const glm::vec3 m = ggx_sample_visible_normal(wo, alpha, u);
    if (half) *half = m;
    wi = 2.0f * glm::dot(wo, m) * m - wo;
    if (wi.z <= 0.0f) return 0.0f;
    const float lo = ggx_lambda(wo, alpha), li = ggx_lambda(wi, alpha);
    return (1.0f + lo) / (1.0f + lo + li);
}

} // namespace pm::detail
