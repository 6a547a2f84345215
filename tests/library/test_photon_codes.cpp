// The packed forms a photon map stores: octahedral unit vectors and
// shared-exponent RGB. Round-trip error bounds, the edge cases (zero, negative
// zero, huge, denormal and non-finite values; directions on the octahedron's
// seams and at its poles), no NaN from any code, and the stochastic rounding
// unbiased.
#include "photons/octahedral.hpp"
#include "photons/photon_store.hpp"
#include "photons/shared_exponent.hpp"
#include "sampling/rng.hpp"
#include "sampling/warps.hpp"

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <cfloat>
#include <cmath>
#include <limits>
#include <vector>

using namespace pm::detail;

namespace {

// Largest angle between a unit vector and its octahedral decoding (rad);
// 16-bit coordinates with the best of the four neighbouring codes.
constexpr float kMaxOctahedralError = 2e-4f; // measured 1.3e-4 (0.007 deg), near the square's corners

float angle(const glm::vec3& a, const glm::vec3& b) {
    // atan2 of |a x b| and a . b: accurate at tiny angles, unlike acos.
    return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
}

void expect_round_trip(const glm::vec3& n, const char* what) {
    const glm::vec3 d = decode_octahedral(encode_octahedral(n));
    ASSERT_TRUE(std::isfinite(d.x) && std::isfinite(d.y) && std::isfinite(d.z)) << what;
    EXPECT_NEAR(glm::length(d), 1.0f, 1e-6f) << what;
    const glm::vec3 unit = glm::normalize(n / std::max({std::abs(n.x), std::abs(n.y), std::abs(n.z)})); // huge/denormal-safe
    EXPECT_LE(angle(unit, d), kMaxOctahedralError) << what << " (" << n.x << ", " << n.y << ", " << n.z << ")";
}

} // namespace

TEST(Octahedral, RandomDirectionsRoundTripWithinTheBound) {
    Rng rng(1, RngDomain::tests, 40);
    float worst = 0.0f;
    for (int i = 0; i < 200'000; ++i) {
        const glm::vec3 n = sample_sphere_rejection(rng);
        const glm::vec3 d = decode_octahedral(encode_octahedral(n));
        worst = std::max(worst, angle(n, d));
    }
    EXPECT_LE(worst, kMaxOctahedralError);
    EXPECT_GT(worst, 0.0f); // the test can see an error at all
}

TEST(Octahedral, AxesArePoleExactAndSeamsRoundTrip) {
    // The six axes (the poles and the square's corners and edge midpoints) exactly.
    for (const glm::vec3 axis : {glm::vec3(1, 0, 0), glm::vec3(-1, 0, 0), glm::vec3(0, 1, 0), glm::vec3(0, -1, 0),
                                 glm::vec3(0, 0, 1), glm::vec3(0, 0, -1)})
        EXPECT_EQ(decode_octahedral(encode_octahedral(axis)), axis);
    // Negative zeros encode like zeros.
    EXPECT_EQ(decode_octahedral(encode_octahedral({-0.0f, -0.0f, -1.0f})), glm::vec3(0, 0, -1));
    EXPECT_EQ(decode_octahedral(encode_octahedral({-0.0f, 0.0f, 1.0f})), glm::vec3(0, 0, 1));
    // The equator (z = 0, the fold), the x = 0 and y = 0 seams of both
    // hemispheres, and just either side of the fold.
    for (int i = 0; i <= 3600; ++i) {
        const float a = float(i) * float(2.0 * M_PI / 3600.0);
        const float c = std::cos(a), s = std::sin(a);
        expect_round_trip({c, s, 0.0f}, "equator");
        expect_round_trip({c, s, 1e-7f}, "above the fold");
        expect_round_trip({c, s, -1e-7f}, "below the fold");
        expect_round_trip({c, 0.0f, s}, "y = 0 seam");
        expect_round_trip({-0.0f, c, s}, "x = 0 seam");
    }
    // Near the poles, where the lower hemisphere's corners meet.
    for (float e : {1e-3f, 1e-5f, 1e-7f})
        for (const glm::vec3 n : {glm::vec3(e, e, -1), glm::vec3(-e, e, -1), glm::vec3(e, -e, -1), glm::vec3(-e, -e, -1),
                                  glm::vec3(e, -e, 1)})
            expect_round_trip(glm::normalize(n), "near a pole");
}

TEST(Octahedral, DegenerateInputsAndEveryCodeDecodeFinite) {
    const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
    for (const glm::vec3 bad : {glm::vec3(0.0f), glm::vec3(-0.0f), glm::vec3(nan, 0, 1), glm::vec3(inf, 0, 0)})
        EXPECT_EQ(decode_octahedral(encode_octahedral(bad)), glm::vec3(0, 0, 1));
    // Non-unit inputs encode their direction; huge ones do not overflow.
    expect_round_trip({3e38f, -3e38f, 1e38f}, "huge");
    // Denormal vectors, where the FPU keeps denormals (the renderer's threads may flush them).
    volatile float denormal = 1e-40f;
    if (denormal * 1.0f != 0.0f) expect_round_trip({1e-40f, 2e-40f, -1e-40f}, "denormal");
    // Every code, including the never-written -32768, decodes to a finite unit vector.
    for (std::uint32_t u = 0; u < 65536; u += 7)
        for (std::uint32_t v : {0u, 1u, 32767u, 32768u, 32769u, 65535u, u}) {
            const glm::vec3 d = decode_octahedral((u << 16) | v);
            ASSERT_TRUE(std::isfinite(d.x) && std::isfinite(d.y) && std::isfinite(d.z)) << u << " " << v;
            ASSERT_NEAR(glm::length(d), 1.0f, 1e-6f);
        }
}

TEST(SharedExponent, RoundTripErrorIsWithinOneStepOfTheLargestChannel) {
    using C = PackedRgb32;
    Rng rng(1, RngDomain::tests, 41);
    const int base = C::base_for(10.0f);
    for (int i = 0; i < 100'000; ++i) {
        const glm::vec3 v(rng.uniform() * 10.0f, rng.uniform() * rng.uniform() * 10.0f, rng.uniform() * 1e-3f);
        const float largest = std::max({v.x, v.y, v.z});
        const glm::vec3 d = C::decode(C::encode(v, base, glm::vec3(rng.uniform())), base);
        // Step: 2^(1-M) of the largest channel at most (its mantissa is at least 2^(M-1) - 1).
        const float step = largest * std::ldexp(1.0f, 1 - 9) * 1.01f;
        for (int c = 0; c < 3; ++c) ASSERT_LE(std::abs(d[c] - v[c]), step) << i << " channel " << c;
        // Nearest rounding: half a step.
        const glm::vec3 n = C::decode(C::encode(v, base, glm::vec3(0.5f)), base);
        for (int c = 0; c < 3; ++c) ASSERT_LE(std::abs(n[c] - v[c]), 0.5f * step) << i;
    }
}

TEST(SharedExponent, StochasticRoundingIsUnbiased) {
    // The mean of many dithered codes of one value is the value, channel by
    // channel, to within the dither's own noise (a step / sqrt(12 n)).
    using C = PackedRgb32;
    const int base = C::base_for(1.0f);
    for (const glm::vec3 v : {glm::vec3(0.7331f, 0.01234f, 0.0f), glm::vec3(1.0f, 0.999f, 0.5f),
                              glm::vec3(3e-12f, 0.0f, 1e-12f)}) { // the last below 2^base: gradual underflow
        Rng rng(1, RngDomain::tests, 42);
        glm::dvec3 sum(0.0);
        constexpr int n = 200'000;
        for (int i = 0; i < n; ++i) sum += glm::dvec3(C::decode(C::encode(v, base, glm::vec3(rng.uniform())), base));
        const double largest = std::max({v.x, v.y, v.z});
        const double step = std::max(largest * std::ldexp(1.0, 1 - 9), std::ldexp(1.0, base - 9));
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(sum[c] / n, v[c], 5.0 * step / std::sqrt(12.0 * n)) << c;
        // Deterministic rounding to nearest would be off by up to half a step here.
    }
}

TEST(SharedExponent, EdgeCasesNeverDecodeToNaNOrInfinity) {
    using C = PackedRgb32;
    const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
    const int base = C::base_for(1.0f);
    // Zero, negative zero, negative and NaN: zero.
    for (const glm::vec3 v : {glm::vec3(0.0f), glm::vec3(-0.0f), glm::vec3(-1.0f, 0.0f, 0.0f), glm::vec3(nan)}) {
        EXPECT_EQ(C::encode(v, base, glm::vec3(0.9f)), 0u);
        EXPECT_EQ(C::decode(C::encode(v, base, glm::vec3(0.9f)), base), glm::vec3(0.0f));
    }
    // Huge: FLT_MAX and +inf at their own base stay finite and close.
    const int top = C::base_for(FLT_MAX);
    for (const float huge : {FLT_MAX, inf}) {
        const glm::vec3 d = C::decode(C::encode(glm::vec3(huge, 1.0f, 0.0f), top, glm::vec3(0.99f)), top);
        ASSERT_TRUE(std::isfinite(d.x));
        EXPECT_NEAR(d.x / FLT_MAX, 1.0, 1e-2);
    }
    // Above the base's range: saturates at the largest code, finite.
    const glm::vec3 sat = C::decode(C::encode(glm::vec3(1e30f), base, glm::vec3(0.5f)), base);
    EXPECT_TRUE(std::isfinite(sat.x) && sat.x > 1.0f);
    // Denormal power at its own base: full precision.
    // Denormals may be flushed in this process (Embree sets FTZ/DAZ on the
    // threads that render, and library_tests runs in one process under
    // run_sanitized.sh): then take the smallest value whose half is normal.
    volatile float tiny_v = 1e-40f;
    const float tiny = tiny_v * 1.0f == 0.0f ? 2.0f * FLT_MIN : 1e-40f;
    const int tiny_base = C::base_for(tiny);
    const glm::vec3 dt = C::decode(C::encode(glm::vec3(tiny, tiny * 0.5f, 0.0f), tiny_base, glm::vec3(0.5f)), tiny_base);
    EXPECT_NEAR(dt.x / tiny, 1.0, std::ldexp(1.0, -9));
    EXPECT_NEAR(dt.y / tiny, 0.5, std::ldexp(1.0, -9));
    // Every exponent with full mantissas, at extreme bases: finite, never NaN.
    for (int b : {-300, -160, -126, 0, 100, 127, 200})
        for (std::uint64_t e = 0; e <= std::uint64_t(C::kMaxExponent); ++e) {
            const std::uint64_t word = (e << 27) | (std::uint64_t(511) << 18) | (std::uint64_t(511) << 9) | 511u;
            const glm::vec3 d = C::decode(word, b);
            ASSERT_TRUE(std::isfinite(d.x) && d.x >= 0.0f) << b << " " << e;
        }
    // The record caches' 62-bit code over the whole float range.
    using R = PackedRgb62;
    const int rb = R::base_for(FLT_MAX);
    EXPECT_EQ(rb, -126); // RecordCache::kBase
    for (const float v : {FLT_MAX, 1.0f, 1e-30f, FLT_MIN, 1e-40f}) {
        const glm::vec3 d = R::decode(R::encode(glm::vec3(v), rb, glm::vec3(0.5f)), rb);
        ASSERT_TRUE(std::isfinite(d.x));
        if (v >= FLT_MIN) EXPECT_NEAR(d.x / v, 1.0, std::ldexp(1.0, -17)) << v;
    }
}

TEST(PhotonStore, KeepsEveryPhotonAndItsPowerSumUnbiased) {
    // Photons on a plane with a spread of colours and magnitudes: the store
    // holds each (by slot) within the codes' bounds, and the summed power --
    // what energy conservation and the density estimate see -- matches the
    // float sum to within the rounding's noise.
    Rng rng(1, RngDomain::tests, 43);
    std::vector<Photon> photons(50'000);
    glm::dvec3 exact(0.0);
    for (auto& p : photons) {
        const float scale = std::ldexp(1.0f, -int(rng.uniform() * 20.0f));
        p = {{rng.uniform(), 0.0f, rng.uniform()},
             scale * glm::vec3(rng.uniform(), rng.uniform() * 0.1f, 1.0f),
             glm::normalize(glm::vec3(rng.uniform() - 0.5f, -1.0f, rng.uniform() - 0.5f)),
             {0.0f, 1.0f, 0.0f}};
        exact += glm::dvec3(p.power);
    }
    const PhotonStore store(photons, 7, RngDomain::tests);
    ASSERT_EQ(store.size(), photons.size());
    glm::dvec3 sum(0.0);
    for (const Photon& p : store) sum += glm::dvec3(p.power);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(sum[c] / exact[c], 1.0, 2e-4) << c;
    // Same photons, same seed: the same store, bit for bit.
    const PhotonStore again(photons, 7, RngDomain::tests);
    for (std::uint32_t s = 0; s < store.size(); s += 97) {
        EXPECT_EQ(store.power(s), again.power(s));
        EXPECT_EQ(store.position(s), again.position(s));
        EXPECT_EQ(store.normal(s), glm::vec3(0, 1, 0));
        EXPECT_LT(glm::dot(store.direction(s), store.normal(s)), 0.0f);
    }
}

TEST(PhotonStore, CodesDoNotChangeWithTheLightsPower) {
    // Powers are coded relative to the brightest photon: a light 1e6 or 1e-6
    // times as strong stores the same codes, so images scale linearly.
    Rng rng(1, RngDomain::tests, 44);
    std::vector<Photon> photons(5'000);
    for (auto& p : photons)
        p = {{rng.uniform(), rng.uniform(), 0.0f}, glm::vec3(rng.uniform(), 0.3f, 0.001f), {0, 0, -1}, {0, 0, 1}};
    const PhotonStore unit(photons, 3, RngDomain::tests);
    for (const float factor : {1e6f, 1e-6f}) {
        std::vector<Photon> scaled = photons;
        for (auto& p : scaled) p.power *= factor;
        const PhotonStore store(scaled, 3, RngDomain::tests);
        for (std::uint32_t s = 0; s < store.size(); ++s)
            for (int c = 0; c < 3; ++c)
                ASSERT_NEAR(store.power(s)[c] / factor, unit.power(s)[c],
                            1e-5f * std::max({unit.power(s).x, unit.power(s).y, unit.power(s).z})) << s;
    }
}

TEST(PhotonStore, SquareRootFreeTestsAgreeWithTheDecodedVectors) {
    // The density estimate tests each photon's direction (sign) and normal
    // (cosine >= 0.5) on the unnormalised decoding: the same verdict as on
    // the unit vectors, away from the cut-off's own rounding.
    Rng rng(1, RngDomain::tests, 45);
    std::vector<Photon> photons(20'000);
    for (auto& p : photons) {
        const glm::vec3 d = sample_sphere_rejection(rng);
        const glm::vec3 m = sample_sphere_rejection(rng);
        p = {{rng.uniform(), rng.uniform(), rng.uniform()}, glm::vec3(1.0f), d, m};
    }
    const PhotonStore store(photons, 5, RngDomain::tests);
    for (int q = 0; q < 20; ++q) {
        const glm::vec3 n = sample_sphere_rejection(rng);
        for (std::uint32_t s = 0; s < store.size(); ++s) {
            const float cd = glm::dot(store.direction(s), n), cn = glm::dot(store.normal(s), n);
            if (std::abs(cd) > 1e-6f) ASSERT_EQ(store.arrived_against(s, n), cd < 0.0f) << s;
            if (std::abs(cn - 0.5f) > 1e-5f) ASSERT_EQ(store.normal_within(s, n, 0.5f), cn >= 0.5f) << s;
        }
    }
}
