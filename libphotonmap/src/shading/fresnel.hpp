#pragma once
// Exact dielectric Fresnel reflectance and Snell refraction.
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>
#include <algorithm>
#include <cmath>

namespace pm::detail {

// Unpolarised reflectance for light arriving with cos_i (> 0) from the side
// of index 1 into index eta = n_t / n_i. Total internal reflection gives 1.
inline float fresnel_dielectric(float cos_i, float eta) {
    cos_i = std::clamp(cos_i, 0.0f, 1.0f);
    const float sin2_t = (1.0f - cos_i * cos_i) / (eta * eta);
    if (sin2_t >= 1.0f) return 1.0f;
    const float cos_t = std::sqrt(std::max(0.0f, 1.0f - sin2_t));
    const float rs = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    const float rp = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    return 0.5f * (rs * rs + rp * rp);
}

inline glm::vec3 reflect(const glm::vec3& wi_in, const glm::vec3& n) { return wi_in - 2.0f * glm::dot(wi_in, n) * n; }

// Refracts travel direction d (unit) through a surface with normal n facing
// the incoming side; eta = n_t / n_i. Returns false on total internal reflection.
inline bool refract(const glm::vec3& d, const glm::vec3& n, float eta, glm::vec3& out) {
    const float cos_i = -glm::dot(d, n);
    const float sin2_t = (1.0f - cos_i * cos_i) / (eta * eta);
    if (sin2_t >= 1.0f) return false;
    const float cos_t = std::sqrt(std::max(0.0f, 1.0f - sin2_t));
    out = glm::normalize(d / eta + (cos_i / eta - cos_t) * n);
    return true;
}

} // namespace pm::detail
