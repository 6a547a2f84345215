// The PNG tone curves: clip is exact below 1; the ACES fit is monotone, maps
// black to black, rolls highlights off below white instead of clipping, and
// treats NaN/Inf/negative input as black like clip does.
#include "image/tonemap.hpp"

#include <photonmap/error.hpp>
#include <photonmap/image_io.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace {

float aces_gray(float v) {
    float rgb[3] = {v, v, v};
    pm::detail::aces_fitted(rgb);
    return rgb[1];
}

TEST(ToneCurve, AcesIsMonotoneAndRollsHighlightsOff) {
    EXPECT_NEAR(aces_gray(0.0f), 0.0f, 1e-3f);
    float prev = -1.0f;
    for (float v = 0.0f; v < 64.0f; v = v * 1.25f + 0.001f) {
        const float y = aces_gray(v);
        EXPECT_GE(y, prev) << "at " << v;
        EXPECT_LE(y, 1.0f);
        prev = y;
    }
    // Where clip burns out (2x white), the filmic curve still separates values.
    EXPECT_LT(aces_gray(2.0f), aces_gray(4.0f));
    EXPECT_LT(aces_gray(2.0f), 1.0f);
    EXPECT_GT(aces_gray(1000.0f), 0.95f);
    // Mid grey 0.18 comes out near 0.106 display-linear (the ACES look is darker
    // than clip; docs/cli.md suggests --exposure 1.6 to match).
    EXPECT_NEAR(aces_gray(0.18f), 0.106f, 0.005f);
}

TEST(ToneCurve, NonFiniteIsBlackUnderBothCurves) {
    const float bad[3] = {std::numeric_limits<float>::quiet_NaN(), -1.0f, std::numeric_limits<float>::infinity()};
    for (pm::ToneCurve t : {pm::ToneCurve::clip, pm::ToneCurve::aces}) {
        std::uint8_t out[3];
        pm::detail::to_srgb8(bad, pm::PngOptions{.exposure = 1.0f, .tone = t}, out);
        EXPECT_EQ(out[0], 0);
        EXPECT_EQ(out[1], 0);
    }
}

TEST(ToneCurve, ClipIsTheSrgbCurveTimesExposure) {
    const float px[3] = {0.25f, 0.5f, 2.0f};
    std::uint8_t out[3];
    pm::detail::to_srgb8(px, pm::PngOptions{.exposure = 2.0f}, out);
    EXPECT_EQ(out[0], std::lround(pm::detail::linear_to_srgb(0.5f) * 255.0f));
    EXPECT_EQ(out[1], 255);
    EXPECT_EQ(out[2], 255);
}

TEST(ToneCurve, NamesRoundTrip) {
    for (pm::ToneCurve t : {pm::ToneCurve::clip, pm::ToneCurve::aces})
        EXPECT_EQ(pm::tone_curve_from_string(pm::to_string(t)), t);
    EXPECT_EQ(pm::tone_curve_from_string("filmic"), pm::ToneCurve::aces);
    EXPECT_THROW(pm::tone_curve_from_string("sepia"), pm::SettingsError);
}

} // namespace
