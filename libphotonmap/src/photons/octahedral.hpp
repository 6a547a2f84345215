#pragma once
// Unit vectors in 32 bits: the octahedral map (Meyer et al. 2010; Cigolle et
// al. 2014), two 16-bit signed-normalised coordinates. The largest angle
// between a unit vector and its decoding is about 1.3e-4 rad (0.007 deg),
// checked by tests/library/test_photon_codes.cpp; the six axes encode exactly.
#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace pm::detail {

namespace octahedral_detail {

constexpr float kScale = 32767.0f;

inline float sign_not_zero(float v) { return v >= 0.0f ? 1.0f : -1.0f; }

// On the octahedron |x| + |y| + |z| = 1, not unit length.
inline glm::vec3 unfold_unnormalised(float u, float v) {
    glm::vec3 n(u, v, 1.0f - std::abs(u) - std::abs(v));
    // The lower hemisphere is folded over the diagonals of the square.
    const float t = std::max(-n.z, 0.0f);
    n.x -= t * sign_not_zero(n.x);
    n.y -= t * sign_not_zero(n.y);
    return n;
}

// The length is at least 1/sqrt(3): never 0.
inline glm::vec3 unfold(float u, float v) { return glm::normalize(unfold_unnormalised(u, v)); }

inline std::uint32_t pack(int u, int v) {
    return (std::uint32_t(std::uint16_t(std::int16_t(u))) << 16) | std::uint32_t(std::uint16_t(std::int16_t(v)));
}

} // namespace octahedral_detail

inline glm::vec3 decode_octahedral(std::uint32_t code) {
    using namespace octahedral_detail;
    const auto u = float(std::int16_t(std::uint16_t(code >> 16)));
    const auto v = float(std::int16_t(std::uint16_t(code & 0xffffu)));
    // -32768 is never written; clamp so it still decodes inside the square.
    return unfold(std::max(u / kScale, -1.0f), std::max(v / kScale, -1.0f));
}

// The decoded direction before normalisation (length in [1/sqrt(3), 1]): what
// a sign or cosine test needs without a square root (radiance_estimate.cpp).
inline glm::vec3 decode_octahedral_unnormalised(std::uint32_t code) {
    using namespace octahedral_detail;
    const auto u = float(std::int16_t(std::uint16_t(code >> 16)));
    const auto v = float(std::int16_t(std::uint16_t(code & 0xffffu)));
    return unfold_unnormalised(std::max(u / kScale, -1.0f), std::max(v / kScale, -1.0f));
}

// `n` need not be unit length; a zero, infinite or NaN vector encodes as +z.
inline std::uint32_t encode_octahedral(const glm::vec3& n_in) {
    using namespace octahedral_detail;
    if (!(std::isfinite(n_in.x) && std::isfinite(n_in.y) && std::isfinite(n_in.z))) return pack(0, 0);
    const float largest = std::max({std::abs(n_in.x), std::abs(n_in.y), std::abs(n_in.z)});
    if (!(largest > 0.0f)) return pack(0, 0);
    const glm::vec3 n = n_in / largest; // no overflow for huge, no underflow for denormal vectors
    const float l1 = std::abs(n.x) + std::abs(n.y) + std::abs(n.z);
    float u = n.x / l1, v = n.y / l1;
    if (n.z < 0.0f) {
        const float fu = (1.0f - std::abs(v)) * sign_not_zero(u);
        const float fv = (1.0f - std::abs(u)) * sign_not_zero(v);
        u = fu;
        v = fv;
    }
    u = std::clamp(u, -1.0f, 1.0f) * kScale;
    v = std::clamp(v, -1.0f, 1.0f) * kScale;
    // Of the four neighbouring codes, the one that decodes nearest to n
    // (rounding each coordinate alone is up to twice as far off).
    const glm::vec3 unit = glm::normalize(n);
    std::uint32_t best = 0;
    float best_cos = -2.0f;
    for (const float cu : {std::floor(u), std::ceil(u)})
        for (const float cv : {std::floor(v), std::ceil(v)}) {
            const std::uint32_t code = pack(int(cu), int(cv));
            const float c = glm::dot(decode_octahedral(code), unit);
            if (c > best_cos) {
                best_cos = c;
                best = code;
            }
        }
    return best;
}

} // namespace pm::detail
