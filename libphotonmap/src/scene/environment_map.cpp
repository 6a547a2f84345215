#include "environment_map.hpp"

#include "../sampling/warps.hpp"
#include <photonmap/error.hpp>

#include <algorithm>
#include <cmath>

namespace pm::detail {

namespace {

// The sampling grid has at most this many cells across (blocks of pixels
// beyond), so that a 16k image does not need a 2 GB table.
constexpr int kMaxCells = 2048;

float channel_mean(const float* rgb) { return (rgb[0] + rgb[1] + rgb[2]) / 3.0f; }

} // namespace

glm::vec2 direction_to_equirect(const glm::vec3& d) {
    float u = 0.5f + std::atan2(d.z, d.x) / (2.0f * kPi);
    if (!(u < 1.0f)) u = 0.0f; // atan2 = pi exactly: the seam, u = 1 == u = 0
    if (!(u >= 0.0f)) u = 0.0f;
    const float v = std::min(std::acos(std::clamp(d.y, -1.0f, 1.0f)) / kPi, 0x1.fffffep-1f);
    return {u, v};
}

glm::vec3 equirect_to_direction(glm::vec2 uv) {
    const float phi = 2.0f * kPi * (uv.x - 0.5f), theta = kPi * uv.y;
    const float st = std::sin(theta);
    return {st * std::cos(phi), std::cos(theta), st * std::sin(phi)};
}

EnvironmentMap::EnvironmentMap(glm::vec3 radiance)
    : m_constant(glm::max(radiance, glm::vec3(0.0f))), m_name("constant") {
    m_integral = 4.0f * kPi * m_constant;
}

EnvironmentMap::EnvironmentMap(Image image, glm::vec3 scale, std::string name)
    : m_image(std::move(image)), m_scale(glm::max(scale, glm::vec3(0.0f))), m_name(std::move(name)) {
    const int w = m_image.width, h = m_image.height;
    if (w <= 0 || h <= 0) throw ImageError(m_name + ": empty environment image");
    for (float& c : m_image.rgb) {
        if (!std::isfinite(c)) throw ImageError(m_name + ": the environment image holds a non-finite value");
        c = std::max(c, 0.0f); // filtered EXRs may carry small negatives
    }

    // Exact integral of the piecewise-constant radiance: each row of pixels
    // spans 2 pi (cos theta0 - cos theta1) / w steradians per pixel.
    glm::dvec3 integral(0.0);
    for (int y = 0; y < h; ++y) {
        const double band = 2.0 * M_PI / w * (std::cos(M_PI * y / h) - std::cos(M_PI * (y + 1) / h));
        glm::dvec3 row(0.0);
        for (int x = 0; x < w; ++x) {
            const float* p = &m_image.rgb[(std::size_t(y) * std::size_t(w) + std::size_t(x)) * 3];
            row += glm::dvec3(p[0], p[1], p[2]);
        }
        integral += row * band;
    }
    m_integral = glm::vec3(integral) * m_scale;

    // Sampling weights: mean radiance of each block times sin(theta) at its
    // centre, the Jacobian of the equirectangular map (dw = 2 pi^2 sin(theta) du dv).
    const int block = std::max(1, (std::max(w, h) + kMaxCells - 1) / kMaxCells);
    const int nu = (w + block - 1) / block, nv = (h + block - 1) / block;
    std::vector<double> weights(std::size_t(nu) * std::size_t(nv), 0.0);
    const float mean_scale = (m_scale.x + m_scale.y + m_scale.z) / 3.0f;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            weights[std::size_t(y / block) * std::size_t(nu) + std::size_t(x / block)] +=
                channel_mean(&m_image.rgb[(std::size_t(y) * std::size_t(w) + std::size_t(x)) * 3]);
    for (int j = 0; j < nv; ++j) {
        const double sin_theta = std::sin(M_PI * (j + 0.5) / nv);
        for (int i = 0; i < nu; ++i) weights[std::size_t(j) * std::size_t(nu) + std::size_t(i)] *= sin_theta * mean_scale;
    }
    m_distribution = Distribution2D(weights, std::size_t(nu), std::size_t(nv));
}

glm::vec3 EnvironmentMap::radiance(const glm::vec3& dir) const {
    if (is_constant()) return m_constant;
    const glm::vec2 uv = direction_to_equirect(dir);
    const int x = std::min(m_image.width - 1, int(uv.x * float(m_image.width)));
    const int y = std::min(m_image.height - 1, int(uv.y * float(m_image.height)));
    const float* p = &m_image.rgb[(std::size_t(y) * std::size_t(m_image.width) + std::size_t(x)) * 3];
    return glm::vec3(p[0], p[1], p[2]) * m_scale;
}

EnvironmentSample EnvironmentMap::sample(glm::vec2 u) const {
    EnvironmentSample s;
    if (is_constant()) {
        const float z = 1.0f - 2.0f * u.x, r = std::sqrt(std::max(0.0f, 1.0f - z * z));
        const float phi = 2.0f * kPi * u.y;
        s.dir = {r * std::cos(phi), z, r * std::sin(phi)};
        s.radiance = m_constant;
        s.pdf = 1.0f / (4.0f * kPi);
        return s;
    }
    if (!m_distribution.valid()) return s;
    const Distribution2D::Sample ds = m_distribution.sample(u);
    s.dir = equirect_to_direction(ds.uv);
    // sin(theta) from the direction, as pdf() computes it (precise near the poles).
    const float sin_theta = std::sqrt(s.dir.x * s.dir.x + s.dir.z * s.dir.z);
    if (!(sin_theta > 0.0f)) return s;
    s.radiance = radiance(s.dir);
    s.pdf = float(ds.pdf / (2.0 * M_PI * M_PI * double(sin_theta)));
    return s;
}

float EnvironmentMap::pdf(const glm::vec3& dir) const {
    if (is_constant()) return 1.0f / (4.0f * kPi);
    const float sin_theta = std::sqrt(dir.x * dir.x + dir.z * dir.z);
    if (!(sin_theta > 0.0f)) return 0.0f;
    return float(m_distribution.pdf(direction_to_equirect(dir)) / (2.0 * M_PI * M_PI * double(sin_theta)));
}

std::size_t EnvironmentMap::bytes() const {
    return m_image.rgb.size() * sizeof(float) + m_distribution.nu() * m_distribution.nv() * 2 * sizeof(double);
}

} // namespace pm::detail
