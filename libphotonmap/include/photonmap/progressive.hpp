#pragma once
// Progressive photon mapping: a frame refined by passes of fresh photons
// whose estimates shrink their radii, so that the photon maps' bias goes to
// zero as passes add up (probabilistic PPM, Knaus and Zwicker 2011: each pass
// an independent image, the radius of pass i shrunk to r_1^2 i^(alpha - 1)).
//
// Pass 1 is render() with the given (cached) maps, settings and options, so
// the first refinement costs what a frame costs. Every later pass builds maps
// of its own from the first maps' settings with a seed of its own, and reads
// them only with estimators whose bias shrinks with the radius: fixed-radius
// estimates at the first maps' k-NN radius times the pass's shrinkage (a
// k-NN estimate at the few photons of a shrunken disc is biased), gather
// records whose spacing shrinks alike, no irradiance precompute and no
// approximate glossy evaluation (docs/progressive.md says why each would
// keep a floor). The frame is the mean of its passes, so the same scene,
// settings, seed and pass count give the same image whatever the thread count.
#include <photonmap/frame.hpp>
#include <photonmap/render.hpp>

#include <cstdint>
#include <functional>

namespace pm {

class Scene;
class PhotonMaps;

// What pass `pass` (1-based) estimates with.
struct PassPlan {
    int pass = 1;
    std::uint64_t photon_seed = 1;   // PhotonSettings::seed of the pass's maps
    std::uint64_t sample_seed = 1;   // RenderSettings::seed of its camera samples
    double radius_scale = 1.0;       // r_i / r_1 of both estimates: i^((alpha - 1) / 2)
};

PassPlan plan_pass(int pass, const PhotonSettings& first, const RenderSettings& settings, double alpha);

struct PassReport {
    PassPlan plan;
    double pass_seconds = 0.0;  // this pass: its photon build and its render
    double elapsed = 0.0;       // since the progressive render started
    ErrorEstimate error;        // of the running mean (Frame::error)
};

struct ProgressiveOptions {
    // Threads, cancellation, region, photons view and aux layers for every
    // pass; record caches and approximate glossy apply to the first pass only.
    // Its stopping rules are not used.
    RenderOptions render;
    // Stop after this many passes (> 0), when the next pass, predicted from
    // the last, would end past time_budget seconds (> 0), or when the running
    // mean's estimated error reaches target_error (> 0). At least one is set.
    int max_passes = 0;
    double time_budget = 0.0;
    double target_error = 0.0;
    // Radius shrinkage; Knaus and Zwicker's 2/3 balances noise against bias.
    double alpha = 2.0 / 3.0;
    // Called after each pass with the running mean; return false to stop.
    std::function<bool(const Frame&, const PassReport&)> on_pass;
};

// The running mean of the passes. Frame::passes counts them; Frame::error
// estimates the mean's error: its noise from the passes' spread, its photon
// maps' share from the first maps' model shrunk pass by pass.
// Throws SettingsError (no stopping rule, alpha outside (0, 1)), Cancelled.
Frame render_progressive(const Scene& scene, const PhotonMaps& first, const Camera& camera,
                         const RenderSettings& settings, const ProgressiveOptions& options);

} // namespace pm
