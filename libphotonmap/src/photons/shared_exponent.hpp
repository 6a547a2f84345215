#pragma once
// Non-negative RGB in 3 * M + E bits: one exponent shared by three M-bit
// mantissas (as GL's RGB9E5), relative to a base exponent the caller keeps
// (a photon map picks it from its brightest photon). Channel c decodes as
// m_c * 2^(e + base - M).
//
// Rounding is stochastic: m_c = floor(v_c * 2^(M - e - base) + dither_c) with
// dither uniform in [0, 1) gives E[decoded] = v exactly, so a sum of many
// quantised powers is unbiased (dither 0.5 rounds to nearest instead). The
// exponent is chosen from the largest channel alone, never from the dither, so
// that choice adds no bias; the largest channel's mantissa lies in
// [2^(M-1) - 1, 2^M - 1], i.e. a step of at most 2^(1-M) of the largest channel.
//
// Edge cases (tests/library/test_photon_codes.cpp): zero, negative zero,
// negative values and NaN encode as 0; +inf as the largest float; values
// below 2^base keep their absolute step 2^(base - M) (gradual underflow,
// still unbiased); values above the base's range saturate. Decoding never
// yields NaN or infinity.
#include <glm/vec3.hpp>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace pm::detail {

template <int kMantissaBits, int kExponentBits>
struct SharedExponentRgb {
    static_assert(3 * kMantissaBits + kExponentBits <= 64);
    static constexpr int kBits = 3 * kMantissaBits + kExponentBits;
    static constexpr std::uint64_t kMaxMantissa = (std::uint64_t(1) << kMantissaBits) - 1;
    static constexpr int kMaxExponent = (1 << kExponentBits) - 1;
    // The largest rounding step relative to the largest channel, 2^(1-M).
    static constexpr double kRelativeStep = 2.0 / double(std::uint64_t(1) << kMantissaBits);

    // The base that puts `largest` (and anything smaller) within range, at
    // full precision down to 2^-(kMaxExponent - 1) of it.
    static int base_for(float largest) {
        const float l = sanitise(largest);
        if (!(l > 0.0f)) return -kMaxExponent;
        int x = 0;
        (void)std::frexp(double(l), &x);
        return x + 1 - kMaxExponent;
    }

    // With `scale`, the code of value / scale (decode with the same scale):
    // a set coded relative to its largest value gets the same codes when all
    // its values are multiplied by one factor, so decoding stays linear in
    // the light's power.
    static std::uint64_t encode(const glm::vec3& value, int base, const glm::vec3& dither, double scale = 1.0) {
        const double c[3] = {sanitise(value.x) / scale, sanitise(value.y) / scale, sanitise(value.z) / scale};
        const double largest = std::max({c[0], c[1], c[2]});
        if (!(largest > 0.0)) return 0;
        int x = 0;
        const double f = std::frexp(largest, &x); // largest = f 2^x, f in [0.5, 1)
        int e = x - base;
        if (std::ldexp(f, kMantissaBits) > double(kMaxMantissa)) ++e; // would round past 2^M - 1
        e = std::clamp(e, 0, kMaxExponent);
        const int shift = kMantissaBits - e - base;
        const float d[3] = {dither.x, dither.y, dither.z};
        std::uint64_t word = std::uint64_t(e);
        for (int i = 0; i < 3; ++i) {
            const double scaled = std::floor(std::ldexp(c[i], shift) + double(std::clamp(d[i], 0.0f, 0.99999994f)));
            const auto m = std::uint64_t(std::min(scaled, double(kMaxMantissa)));
            word = (word << kMantissaBits) | m;
        }
        return word;
    }

    static glm::vec3 decode(std::uint64_t word, int base, double scale = 1.0) {
        const std::uint64_t mask = kMaxMantissa;
        const int e = int((word >> (3 * kMantissaBits)) & std::uint64_t(kMaxExponent));
        const double step = power_of_two(e + base - kMantissaBits) * scale;
        const auto channel = [&](int i) {
            const double v = double((word >> ((2 - i) * kMantissaBits)) & mask) * step;
            return float(std::min(v, double(FLT_MAX)));
        };
        return {channel(0), channel(1), channel(2)};
    }

private:
    static float sanitise(float v) { return v > 0.0f ? std::min(v, FLT_MAX) : 0.0f; } // NaN > 0 is false

    static double power_of_two(int k) {
        if (k < -1022 || k > 1023) return std::ldexp(1.0, k);
        const std::uint64_t bits = std::uint64_t(k + 1023) << 52;
        double d;
        std::memcpy(&d, &bits, sizeof d);
        return d;
    }
};

// Photon power and precomputed irradiance: 9-bit mantissas, 32 bits.
using PackedRgb32 = SharedExponentRgb<9, 5>;

// PackedRgb32 relative to the largest channel of a set of values (a photon
// map's powers, the precomputed irradiance): full precision down to 2^-30 of
// it, and codes that do not change when the light's power does.
class RelativeRgb32 {
public:
    RelativeRgb32() = default;
    explicit RelativeRgb32(float largest)
        : m_scale(largest > 0.0f && std::isfinite(largest) ? double(largest) : (largest > 0.0f ? double(FLT_MAX) : 1.0)),
          m_base(PackedRgb32::base_for(1.0f)) {}
    std::uint32_t encode(const glm::vec3& v, const glm::vec3& dither) const {
        return std::uint32_t(PackedRgb32::encode(v, m_base, dither, m_scale));
    }
    glm::vec3 decode(std::uint32_t word) const { return PackedRgb32::decode(word, m_base, m_scale); }

private:
    double m_scale = 1.0;
    int m_base = 0;
};
// Record cache values: 18-bit mantissas and a float-wide exponent, 62 bits.
using PackedRgb62 = SharedExponentRgb<18, 8>;

} // namespace pm::detail
