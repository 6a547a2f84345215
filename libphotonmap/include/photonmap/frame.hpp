#pragma once
#include <cstdint>
// A rendered frame: one linear RGB float image per component layer.
#include <photonmap/camera.hpp>
#include <photonmap/layers.hpp>
#include <photonmap/settings.hpp>

#include <array>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace pm {

// Row-major, row 0 at the top, RGB interleaved, linear radiance.
struct Image {
    int width = 0;
    int height = 0;
    std::vector<float> rgb;
    Image() = default;
    Image(int w, int h) : width(w), height(h), rgb(std::size_t(w) * h * 3, 0.0f) {}
};

// Per-pixel data for compositing and denoisers, rendered on request
// (RenderOptions::aux_layers) from the same jittered camera samples as the
// beauty layers: the first surface each sample hits.
struct AuxLayers {
    Image albedo;              // mean base colour at the first hit (black where nothing is hit)
    Image normal;              // mean world-space shading normal facing the camera (0 where nothing is hit)
    std::vector<float> depth;  // nearest camera-space depth along the view axis, +inf where nothing is hit
};

// A frame's estimate of its own error against the converged image of the
// same scene, camera and settings: RMSE of the combined layer over pixels and
// linear RGB channels, in two parts that add in quadrature.
struct ErrorEstimate {
    double rmse = 0.0;       // sqrt(noise^2 + photon_map^2)
    // Sampling noise of the pixel means (camera jitter, gather rays, glossy
    // and light samples): from each pixel's own samples where it took two or
    // more, from a second independent estimate at probe pixels elsewhere.
    double noise = 0.0;
    // The photon maps' share (density-estimation noise and blur), which every
    // frame of the same maps repeats and more samples do not reduce.
    double photon_map = 0.0;
    std::uint64_t probe_pixels = 0; // pixels given a second estimate for the noise term
};

// Which rule ended a frame's sampling (RenderOptions).
enum class StopRule {
    samples,      // the settings' spp / max_spp, as asked
    target_error, // the estimated error reached RenderOptions::target_error
    time_budget,  // another round would have passed RenderOptions::time_budget
    error_floor,  // the photon-map error alone is above the target: more samples cannot reach it
    round_limit,  // the rounds' cap (RenderOptions::max_rounds) before the target
    caller,       // the caller's callback asked to stop (progressive rendering)
};
const char* to_string(StopRule r);

// Ordered (phase name, seconds) pairs.
using PhaseTimings = std::vector<std::pair<std::string, double>>;

struct Frame {
    int width = 0;
    int height = 0;
    // Indexed by Layer; a layer the render plan skipped is absent (nullopt).
    std::array<std::optional<Image>, kLayerCount> layers;
    std::optional<AuxLayers> aux;
    Camera camera;             // what was rendered (for the EXR's worldToCamera / worldToNDC)
    RenderSettings settings;   // with which settings
    PhaseTimings timings;
    std::vector<std::string> warnings;
    double mean_spp = 0.0; // camera samples per pixel taken (adaptive sampling varies it)
    // Samples dropped as NaN/inf; each pixel is the mean of its finite samples.
    std::uint64_t non_finite_samples = 0;
    ErrorEstimate error;
    StopRule stopped_by = StopRule::samples;
    int rounds = 1; // sampling rounds taken (more than 1 only under a stopping rule)
    int passes = 1; // photon passes averaged (more than 1 only from render_progressive)

    bool has(Layer l) const { return layers[std::size_t(l)].has_value(); }
    const Image& layer(Layer l) const; // throws pm::Error when absent
};

} // namespace pm
