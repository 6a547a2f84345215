#pragma once
// Shared checks of the stress suite: every case asserts the same invariants
// (finite, non-negative, bounded in time) before its own analytic expectation.
#include "../support/gltf_builder.hpp"

#include "photons/photon_maps_data.hpp"
#include <photonmap/photonmap.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <string>

namespace pm::stress {

// Wall-clock stopwatch for the "no hang" bound of each case. CTest's TIMEOUT
// kills a real hang; these bounds catch a case that became pathologically slow.
class Stopwatch {
public:
    double seconds() const { return std::chrono::duration<double>(Clock::now() - m_t0).count(); }

private:
    using Clock = std::chrono::steady_clock;
    Clock::time_point m_t0 = Clock::now();
};

// Every value of the image finite and >= 0; names the first bad pixel.
inline ::testing::AssertionResult image_ok(const Image& img, const std::string& what) {
    if (img.rgb.size() != std::size_t(img.width) * std::size_t(img.height) * 3)
        return ::testing::AssertionFailure() << what << ": buffer size does not match " << img.width << "x"
                                             << img.height;
    for (std::size_t i = 0; i < img.rgb.size(); ++i) {
        const float v = img.rgb[i];
        if (!std::isfinite(v) || v < 0.0f) {
            const std::size_t px = i / 3;
            return ::testing::AssertionFailure() << what << ": pixel (" << px % std::size_t(img.width) << ", "
                                                 << px / std::size_t(img.width) << ") channel " << i % 3 << " = "
                                                 << v;
        }
    }
    return ::testing::AssertionSuccess();
}

// Every present layer of the frame finite and >= 0, and no sample dropped as
// non-finite (the renderer's last line of defence would otherwise hide a NaN).
inline ::testing::AssertionResult frame_ok(const Frame& f) {
    for (Layer l : kAllLayers) {
        if (!f.has(l)) continue;
        if (auto r = image_ok(f.layer(l), to_string(l)); !r) return r;
    }
    for (const std::string& w : f.warnings)
        if (w.find("non-finite") != std::string::npos) return ::testing::AssertionFailure() << "frame warning: " << w;
    return ::testing::AssertionSuccess();
}

// Every stored photon has finite, non-negative power, a unit direction and normal.
inline ::testing::AssertionResult photons_ok(const PhotonMaps& maps) {
    const auto& d = maps.data();
    for (const auto* v : {&d.global, &d.caustic})
        for (const auto& p : *v) {
            for (int c = 0; c < 3; ++c)
                if (!std::isfinite(p.power[c]) || p.power[c] < 0.0f || !std::isfinite(p.position[c]))
                    return ::testing::AssertionFailure() << "photon with power (" << p.power.x << ", " << p.power.y
                                                         << ", " << p.power.z << ")";
            if (std::abs(glm::length(p.direction) - 1.0f) > 1e-3f || std::abs(glm::length(p.normal) - 1.0f) > 1e-3f)
                return ::testing::AssertionFailure() << "photon with a non-unit direction or normal";
        }
    for (std::uint32_t i = 0; i < d.irradiance.size(); ++i)
        for (int c = 0; c < 3; ++c)
            if (const float e = d.irradiance.irradiance(i)[c]; !std::isfinite(e) || e < 0.0f)
                return ::testing::AssertionFailure() << "precomputed irradiance " << e;
    return ::testing::AssertionSuccess();
}

// Sum of the stored global photons' power (W), per channel.
inline glm::dvec3 stored_power(const detail::PhotonStore& photons) {
    glm::dvec3 s(0.0);
    for (const auto& p : photons) s += glm::dvec3(p.power);
    return s;
}

// Largest channel of any stored photon's power as the tracer made it: the
// store's stochastic rounding (photons/shared_exponent.hpp) may round a
// channel up by one step, at most 2^(1-M) of the photon's largest channel, so
// that much is taken off the largest decoded channel.
inline float max_photon_power(const detail::PhotonStore& photons) {
    float m = 0.0f;
    for (const auto& p : photons) m = std::max({m, p.power.x, p.power.y, p.power.z});
    return float(double(m) / (1.0 + detail::PackedRgb32::kRelativeStep));
}

// Channel-averaged mean of an image over a rectangle.
inline double mean(const Image& img, const PixelRect& r) {
    const glm::dvec3 m = mean_rgb(img, r);
    return (m.x + m.y + m.z) / 3.0;
}
inline double mean(const Image& img) { return mean(img, PixelRect{0, 0, img.width, img.height}); }

inline double max_value(const Image& img) {
    double m = 0.0;
    for (float v : img.rgb) m = std::max(m, double(v));
    return m;
}

// The q-quantile (0..1) of all values of the image.
inline double percentile(const Image& img, double q) {
    std::vector<float> v = img.rgb;
    if (v.empty()) return 0.0;
    const std::size_t k = std::min(v.size() - 1, std::size_t(q * double(v.size())));
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(k), v.end());
    return v[k];
}

// Median of the channel-averaged pixels in a rectangle: unlike the mean, one
// firefly cannot move it (area lights are sampled by area, so a shading point
// next to an emitter's edge draws an unbiased but heavy-tailed 1/d^2 sample).
inline double median(const Image& img, const PixelRect& r) {
    std::vector<double> v;
    for (int y = r.y0; y < r.y1; ++y)
        for (int x = r.x0; x < r.x1; ++x) {
            const std::size_t i = (std::size_t(y) * std::size_t(img.width) + std::size_t(x)) * 3;
            v.push_back((double(img.rgb[i]) + img.rgb[i + 1] + img.rgb[i + 2]) / 3.0);
        }
    if (v.empty()) return 0.0;
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
    return v[v.size() / 2];
}

// The centre (1 - 2 margin) fraction of the frame.
inline PixelRect centre(const Image& img, double margin) {
    return {int(img.width * margin), int(img.height * margin), int(img.width * (1.0 - margin)),
            int(img.height * (1.0 - margin))};
}

inline float pixel(const Image& img, int x, int y, int c = 0) {
    return img.rgb[(std::size_t(y) * std::size_t(img.width) + std::size_t(x)) * 3 + std::size_t(c)];
}

// Small, fast render settings: the stress cases keep images tiny.
inline RenderSettings small_render(int size, int spp, int gather_rays) {
    RenderSettings rs;
    rs.width = rs.height = size;
    rs.spp = spp;
    rs.gather_rays = gather_rays;
    return rs;
}

// A camera as a glTF node rotation looking from eye to target.
inline std::array<float, 4> toward(glm::vec3 eye, glm::vec3 target) {
    return test::look_rotation(glm::normalize(target - eye));
}

} // namespace pm::stress
