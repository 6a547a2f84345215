#pragma once
// What a photon-map build and a frame will cost, and how close the frame
// will come to the converged image, known before either runs: a model of
// the counts that drive the work (triangles, photons emitted and stored,
// pixels, samples), with constants fit to measured runs of bench/cost_grid
// on the reference machine (docs/cost-model.md gives the fit and its error).
#include <photonmap/settings.hpp>

#include <cstddef>
#include <cstdint>

namespace pm {

class Scene;

// The counts that drive a scene's cost, from the scene and a short pilot
// trace of its photons (the same streams as the build: deterministic).
struct WorkProfile {
    std::size_t triangles = 0; // after instancing
    std::size_t lights = 0;
    bool environment = false;  // an environment light (sampled at every hit, seen where rays escape)
    bool global_map = false;   // the maps a build with these settings makes
    bool caustic_map = false;
    double global_stored_per_emitted = 0.0;  // photons stored per photon emitted, from the pilot
    double caustic_stored_per_emitted = 0.0;
    std::uint64_t pilot_photons = 0;         // photons the pilot traced for each map
    // Of a 64x64 grid of rays from the scene's camera 0: the share that
    // first hits a glossy surface (its glossy samples), a mirror or
    // dielectric (its specular chains), and nothing at all.
    double camera_glossy = 0.0;
    double camera_specular = 0.0;
    double camera_miss = 0.0;
    double pilot_seconds = 0.0;              // what the pilot took (not part of the model)
};

// Traces pilot_photons per map the settings call for (none for a map that
// is off), counting what is stored. ~10 ms at the default.
WorkProfile profile_work(const Scene& scene, const PhotonSettings& settings, std::uint64_t pilot_photons = 8192);

struct BuildCost {
    double seconds = 0.0;       // wall time of PhotonMaps::build at the given threads
    std::size_t peak_bytes = 0; // resident bytes the build adds at its peak
    std::size_t map_bytes = 0;  // PhotonMaps::bytes() once built
    std::uint64_t global_stored = 0;
    std::uint64_t caustic_stored = 0;
};

struct FrameCost {
    double seconds = 0.0;           // wall time of render() on maps whose record caches are filled
    double cold_seconds = 0.0;      // the first frame of a build, which fills the records it reads
    double samples_per_pixel = 0.0; // expected, the adaptive pass included
    double rmse = 0.0;              // expected RMSE of the combined layer against the converged image
};

struct CostEstimate {
    BuildCost build;
    FrameCost frame;
};

// How far measured figures stray from the model on the bench grid: each
// measured / predicted ratio lies within [1 / b, b] for these b
// (docs/cost-model.md). photonmapd stops a build that overruns its
// prediction by more than this.
struct CostBounds {
    double build_seconds = 1.0;
    double build_bytes = 1.0;
    double frame_seconds = 1.0;
    double rmse = 1.0;
};
CostBounds cost_bounds();

BuildCost estimate_build(const WorkProfile& work, const PhotonSettings& photons, ThreadSettings threads = {});
FrameCost estimate_frame(const WorkProfile& work, const PhotonSettings& photons, const RenderSettings& render,
                         ThreadSettings threads = {});
// profile_work, then both estimates.
CostEstimate estimate(const Scene& scene, const PhotonSettings& photons, const RenderSettings& render,
                      ThreadSettings threads = {});

} // namespace pm
