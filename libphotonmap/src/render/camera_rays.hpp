#pragma once
#include "../geometry/ray.hpp"
#include "../sampling/rng.hpp"
#include "../sampling/multi_jitter.hpp"
#include "../sampling/warps.hpp"
#include <photonmap/camera.hpp>

#include <glm/geometric.hpp>
#include <cmath>

namespace pm::detail {

// Pinhole or orthographic camera: maps a film position (pixels, row 0 at the
// top) to a ray, with the pixel's footprint as a ray cone.
class CameraRays {
public:
    CameraRays(const Camera& c, int width, int height)
        : m_eye(c.eye), m_forward(c.forward), m_up(c.up), m_right(glm::normalize(glm::cross(c.forward, c.up))),
          m_ortho(c.ymag > 0.0f), m_tan(m_ortho ? c.ymag : std::tan(0.5f * c.yfov)),
          m_aspect(float(width) / float(height)), m_w(float(width)), m_h(float(height)) {}

    Ray ray(float x, float y) const {
        const float sx = (2.0f * x / m_w - 1.0f) * m_tan * m_aspect;
        const float sy = (1.0f - 2.0f * y / m_h) * m_tan;
        Ray r;
        if (m_ortho) {
            r = Ray{m_eye + sx * m_right + sy * m_up, m_forward};
            r.cone_width = 2.0f * m_tan / m_h; // one pixel, constant with distance
        } else {
            r = Ray{m_eye, glm::normalize(m_forward + sx * m_right + sy * m_up)};
            r.cone_spread = 2.0f * m_tan / m_h; // one pixel's angle at the centre
        }
        return r;
    }

private:
    glm::vec3 m_eye, m_forward, m_up, m_right;
    bool m_ortho;
    float m_tan, m_aspect, m_w, m_h;
};

// The pattern of the pass that takes samples [first, first + count) of a pixel.
inline std::uint32_t jitter_pattern(std::uint64_t seed, std::uint64_t pixel, int first) {
    return std::uint32_t(mix64(mix64(seed ^ 0x5851f42d4c957f2dULL) ^ mix64(pixel * 4096u + std::uint64_t(first))));
}

// Camera sample s of the `count` a pass takes in a pixel: correlated
// multi-jittered over the pixel by the pass's pattern (multi_jitter.hpp),
// jittered by the sample's own stream (drawn first), so every pass over the
// same pixel sees the same positions.
inline glm::vec2 pixel_jitter(Rng& rng, int s, int count, std::uint32_t pattern) {
    const float jx = rng.uniform(), jy = rng.uniform();
    return multi_jitter(s, count, pattern, {jx, jy});
}

} // namespace pm::detail
