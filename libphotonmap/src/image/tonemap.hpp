#pragma once
// Linear radiance to display sRGB: exposure, clamp to [0, 1], sRGB transfer curve.
#include <algorithm>
#include <cmath>
#include <cstdint>

namespace pm::detail {

inline float linear_to_srgb(float v) {
    if (!(v > 0.0f)) return 0.0f; // also maps NaN to black
    if (v >= 1.0f) return 1.0f;
    return v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
}

inline std::uint8_t to_srgb8(float linear, float exposure) {
    return std::uint8_t(std::lround(linear_to_srgb(linear * exposure) * 255.0f));
}

} // namespace pm::detail
