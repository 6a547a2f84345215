#pragma once
// The two parts of a frame's estimate of its own error (Frame::error): which
// pixels probe the sampling noise, and the photon maps' share.
#include "../photons/photon_maps_data.hpp"
#include "../sampling/rng.hpp"
#include <photonmap/frame.hpp>

#include <cstdint>

namespace pm::detail {

// One pixel in about this many takes a second, independent estimate where the
// frame took one sample (the noise term's probes; a few per cent more samples).
constexpr std::uint64_t kProbeEvery = 16;

inline bool is_probe_pixel(std::uint64_t seed, std::uint64_t pixel) {
    return mix64(mix64(seed ^ 0x2545f4914f6cdd1dULL) ^ mix64(pixel)) % kProbeEvery == 0;
}

// The photon maps' share of the RMSE: the error the indirect and caustic
// layers carry from the maps' estimates (records and k-NN density
// estimates, frozen for every frame of the same maps), as a relative error
// per layer (photon_map_error.cpp says how it is derived and measured).
// `record_caches`: whether the frame read the record caches.
double photon_map_error(const Frame& frame, const PhotonMapsData& maps, bool record_caches);

} // namespace pm::detail
