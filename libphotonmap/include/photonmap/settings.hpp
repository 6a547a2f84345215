#pragma once
// Settings as plain structs; their defaults live here and nowhere else.
// JSON and key=value (de)serialisation with the same key names is in settings_io.hpp.
#include <cstdint>
#include <string>

namespace pm {

// Force an effect on or off, or let the scene analysis decide.
enum class Toggle { automatic, on, off };

// View-independent settings: everything that shapes the photon maps. Together
// with the scene bytes they identify a cached build.
struct PhotonSettings {
    // Photons emitted for the global map, shared among lights by power.
    std::uint64_t global_photons = 200'000;
    // Photons emitted for the caustic map; only L S+ D paths are kept.
    std::uint64_t caustic_photons = 2'000'000;
    // Safety cap on bounces per photon path: Russian roulette ends paths, and a
    // cap of 16 lost 2 % in a bright mixed-material furnace (a^16 of the light).
    int max_depth = 64;
    // Nearest photons used for the irradiance precomputed at global photons.
    int global_k = 64;
    // Maximum gather radius of the global estimate, as a fraction of the
    // scene's bounding-box diagonal (so results do not depend on scene scale).
    double global_radius = 0.06;
    // Irradiance is precomputed at every n-th global photon (Christensen 1999
    // uses every 4th): 4x less precompute, a smaller lookup tree, same image.
    // 0: no precompute; every lookup estimates from the photons themselves
    // (the nearest point's value is a blur as wide as the points' spacing,
    // which more passes of progressive rendering would not shrink).
    int irradiance_stride = 4;
    std::uint64_t seed = 1;
    // Multiple-scattering energy compensation of rough GGX lobes (Kulla-Conty):
    // 0 = off, single scattering as the glTF spec defines it; 1 = on.
    int energy_compensation = 0;
    Toggle caustics = Toggle::automatic;
    Toggle global_map = Toggle::automatic;
};

// Per-frame settings: only the ray-tracing gather depends on them.
struct RenderSettings {
    int width = 512;
    int height = 512;
    // Jittered, stratified camera samples per pixel in the first pass. The
    // defaults equal the "default" preset: 1 sample everywhere, up to 17 where
    // the adaptive pass sees an edge or noise (the light's outline and its
    // reflections dominate the error; docs/performance.md).
    int spp = 1;
    // Adaptive sampling: a pixel whose samples disagree (standard error of its
    // mean above adaptive_error, in linear radiance) takes further batches of
    // `spp` samples, up to max_spp in all. max_spp <= spp: uniform spp. The
    // decision uses only the pixel's own samples, so images stay deterministic.
    int max_spp = 17;
    double adaptive_error = 0.02;
    // Final-gather rays per camera sample at the first diffuse hit.
    int gather_rays = 4;
    // Shadow rays per area light per camera sample.
    int area_samples = 1;
    // Nearest caustic photons in the caustic radiance estimate.
    int caustic_k = 64;
    // Maximum caustic gather radius, as a fraction of the bounding-box diagonal.
    double caustic_radius = 0.015;
    // Rays that sample a glossy lobe at the first glossy hit.
    int glossy_samples = 4;
    // Safety cap on specular/glossy bounces followed from the camera; Russian
    // roulette on the path throughput ends them long before in practice.
    int max_specular_depth = 64;
    std::uint64_t seed = 1;
};

// Where a worker pool is involved: 0 means all hardware threads.
struct ThreadSettings {
    int threads = 0;
};

std::string to_string(Toggle t);
Toggle toggle_from_string(const std::string& s); // throws SettingsError

// Throws SettingsError naming the field when a value is out of range.
void validate(const PhotonSettings& s);
void validate(const RenderSettings& s);

} // namespace pm
