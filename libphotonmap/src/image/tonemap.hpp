#pragma once
// Linear radiance to display sRGB: exposure, a tone curve, the sRGB transfer curve.
#include <photonmap/image_io.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace pm::detail {

inline float linear_to_srgb(float v) {
    if (!(v > 0.0f)) return 0.0f; // also maps NaN to black
    if (v >= 1.0f) return 1.0f;
    return v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
}

// Stephen Hill's fit of the ACES reference rendering + sRGB output transform
// (BakingLab, MIT): linear sRGB -> ACES AP1-ish space (the fit's input matrix,
// which folds in the RRT's saturation), the fitted RRT+ODT curve, back to
// linear sRGB. Returns display-linear values in [0, 1]; apply linear_to_srgb after.
inline void aces_fitted(float rgb[3]) {
    static constexpr float in[3][3] = {{0.59719f, 0.35458f, 0.04823f},
                                       {0.07600f, 0.90834f, 0.01566f},
                                       {0.02840f, 0.13383f, 0.83777f}};
    static constexpr float out[3][3] = {{1.60475f, -0.53108f, -0.07367f},
                                        {-0.10208f, 1.10813f, -0.00605f},
                                        {-0.00327f, -0.07276f, 1.07602f}};
    float v[3], w[3];
    for (int r = 0; r < 3; ++r) {
        v[r] = 0.0f;
        // NaN, Inf and negative inputs count as 0 (black), as with the clip curve.
        for (int c = 0; c < 3; ++c) v[r] += in[r][c] * (std::isfinite(rgb[c]) ? std::max(rgb[c], 0.0f) : 0.0f);
        const float a = v[r] * (v[r] + 0.0245786f) - 0.000090537f;
        const float b = v[r] * (0.983729f * v[r] + 0.4329510f) + 0.238081f;
        v[r] = a / b;
    }
    for (int r = 0; r < 3; ++r) {
        w[r] = 0.0f;
        for (int c = 0; c < 3; ++c) w[r] += out[r][c] * v[c];
        rgb[r] = std::clamp(w[r], 0.0f, 1.0f);
    }
}

// One pixel to 8-bit sRGB under the options.
inline void to_srgb8(const float* linear, const PngOptions& o, std::uint8_t* out) {
    float v[3] = {linear[0] * o.exposure, linear[1] * o.exposure, linear[2] * o.exposure};
    if (o.tone == ToneCurve::aces) aces_fitted(v);
    for (int c = 0; c < 3; ++c) out[c] = std::uint8_t(std::lround(linear_to_srgb(v[c]) * 255.0f));
}

} // namespace pm::detail
