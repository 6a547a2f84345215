#pragma once
// The two parts of a frame's estimate of its own error (Frame::error): which
// pixels probe the sampling noise, and the photon maps' share.
#include "../photons/photon_maps_data.hpp"
#include "../sampling/rng.hpp"
#include <photonmap/frame.hpp>

#include <algorithm>
#include <cstdint>

namespace pm::detail {

// The probes of the noise term: every pixel is a probe with a probability
// of at least 1 / kProbeEvery, more where the frame differs from its
// neighbours (edges, highlights, fireflies: where the variance lives), and
// each probe counts with the inverse of its probability, so the estimate
// stays unbiased while the heavy tail is sampled (about 1 pixel in 8).
constexpr double kProbeEvery = 16.0;

// A uniform number in [0, 1) for the pixel, fixed by the seed.
inline double probe_draw(std::uint64_t seed, std::uint64_t pixel) {
    return double(mix64(mix64(seed ^ 0x2545f4914f6cdd1dULL) ^ mix64(pixel)) >> 11) * 0x1.0p-53;
}

// The probability of probing a pixel whose largest difference to its four
// neighbours is `d`, where `d_rms` is that difference's RMS over the frame.
inline double probe_probability(double d, double d_rms) {
    const double base = 1.0 / kProbeEvery;
    if (!(d_rms > 0.0)) return base;
    const double r = d / (4.0 * d_rms);
    return std::min(1.0, base + r * r);
}

// The photon maps' share of the RMSE: the error the indirect and caustic
// layers carry from the maps' estimates (records and k-NN density
// estimates, frozen for every frame of the same maps), as a relative error
// per layer (photon_map_error.cpp says how it is derived and measured).
// `record_caches`: whether the frame read the record caches.
double photon_map_error(const Frame& frame, const PhotonMapsData& maps, bool record_caches);

} // namespace pm::detail
