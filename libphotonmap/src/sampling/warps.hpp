#pragma once
// Warps from uniform numbers to directions and points. Each names the density
// it samples with respect to (solid angle or area).
#include "rng.hpp"

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace pm::detail {

inline constexpr float kPi = std::numbers::pi_v<float>;

// The point-light sampler of docs/method.md: draw points in [-1,1]^3 until one falls
// inside the unit ball, then normalise. Uniform over the sphere, pdf 1/(4 pi).
inline glm::vec3 sample_sphere_rejection(Rng& rng) {
    for (;;) {
        const glm::vec3 p(2.0f * rng.uniform() - 1.0f, 2.0f * rng.uniform() - 1.0f,
                          2.0f * rng.uniform() - 1.0f);
        const float l2 = glm::dot(p, p);
        // Reject the centre too: a point that close has no reliable direction.
        if (l2 <= 1.0f && l2 > 1e-6f) return p / std::sqrt(l2);
    }
}

// Shirley-Chiu concentric map of the unit square onto the unit disk.
inline glm::vec2 square_to_disk(glm::vec2 u) {
    const glm::vec2 o = 2.0f * u - 1.0f;
    if (o.x == 0.0f && o.y == 0.0f) return {0.0f, 0.0f};
    float r, theta;
    if (std::abs(o.x) > std::abs(o.y)) {
        r = o.x;
        theta = (kPi / 4.0f) * (o.y / o.x);
    } else {
        r = o.y;
        theta = kPi / 2.0f - (kPi / 4.0f) * (o.x / o.y);
    }
    return {r * std::cos(theta), r * std::sin(theta)};
}

// Cosine-weighted hemisphere around +z: pdf cos(theta) / pi.
inline glm::vec3 square_to_cosine_hemisphere(glm::vec2 u) {
    const glm::vec2 d = square_to_disk(u);
    const float z = std::sqrt(std::max(0.0f, 1.0f - d.x * d.x - d.y * d.y));
    return {d.x, d.y, z};
}

// Uniform in the cone of directions within acos(cos_max) of +z:
// pdf 1 / (2 pi (1 - cos_max)).
inline glm::vec3 square_to_uniform_cone(glm::vec2 u, float cos_max) {
    const float cos_t = 1.0f - u.x * (1.0f - cos_max);
    const float sin_t = std::sqrt(std::max(0.0f, 1.0f - cos_t * cos_t));
    const float phi = 2.0f * kPi * u.y;
    return {sin_t * std::cos(phi), sin_t * std::sin(phi), cos_t};
}

// Uniform barycentrics on a triangle (area measure): returns (b1, b2).
inline glm::vec2 square_to_triangle(glm::vec2 u) {
    const float su = std::sqrt(u.x);
    return {1.0f - su, u.y * su};
}

// Sample i of n: when n is a square, u is moved into cell i of an n-cell grid
// over the unit square (stratified jitter); otherwise u is returned as is.
inline glm::vec2 stratify(int i, int n, glm::vec2 u) {
    const int grid = std::max(1, int(std::sqrt(float(n))));
    if (grid * grid != n) return u;
    return {(float(i % grid) + u.x) / float(grid), (float(i / grid) + u.y) / float(grid)};
}

// Orthonormal basis around a unit normal (Duff et al. 2017, branchless).
struct Frame3 {
    glm::vec3 s, t, n;
    explicit Frame3(const glm::vec3& normal) : n(normal) {
        const float sign = std::copysign(1.0f, n.z);
        const float a = -1.0f / (sign + n.z);
        const float b = n.x * n.y * a;
        s = {1.0f + sign * n.x * n.x * a, sign * b, -sign * n.x};
        t = {b, sign + n.y * n.y * a, -n.y};
    }
    glm::vec3 to_world(const glm::vec3& v) const { return v.x * s + v.y * t + v.z * n; }
    glm::vec3 to_local(const glm::vec3& v) const {
        return {glm::dot(v, s), glm::dot(v, t), glm::dot(v, n)};
    }
};

} // namespace pm::detail
