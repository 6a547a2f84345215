#pragma once
// Self-intersection-free ray origins at any scene scale (Waechter & Binder,
// "A Fast and Robust Method for Avoiding Self-Intersection", Ray Tracing Gems
// ch. 6): the hit point is pushed along the geometric normal by a number of
// float ULPs, so the offset scales with the magnitude of the coordinates
// instead of being a fixed epsilon that fails at 1e-4 or 1e4 metres.
#include <glm/vec3.hpp>
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>

namespace pm::detail {

inline glm::vec3 offset_ray_origin(const glm::vec3& p, const glm::vec3& n) {
    constexpr float origin = 1.0f / 32.0f;
    constexpr float float_scale = 1.0f / 65536.0f;
    constexpr float int_scale = 256.0f;
    // The fixed push near the origin assumes a scene about a metre across; for a
    // smaller point it shrinks with the point's magnitude, or 1.5e-5 m would carry
    // rays through the walls and lights of a 1e-4 m scene.
    const float near = float_scale * std::clamp(std::max({std::abs(p.x), std::abs(p.y), std::abs(p.z)}), 1e-30f, 1.0f);
    glm::vec3 out;
    for (int i = 0; i < 3; ++i) {
        const auto of_i = std::int32_t(int_scale * n[i]);
        const auto bits = std::bit_cast<std::int32_t>(p[i]);
        const float p_i = std::bit_cast<float>(bits + (p[i] < 0.0f ? -of_i : of_i));
        out[i] = std::abs(p[i]) < origin ? p[i] + near * n[i] : p_i;
    }
    return out;
}

// Origin for a ray leaving the surface towards `dir` (either side of it).
inline glm::vec3 spawn_origin(const glm::vec3& p, const glm::vec3& ng, const glm::vec3& dir) {
    const float side = (ng.x * dir.x + ng.y * dir.y + ng.z * dir.z) >= 0.0f ? 1.0f : -1.0f;
    return offset_ray_origin(p, side * ng);
}

} // namespace pm::detail
