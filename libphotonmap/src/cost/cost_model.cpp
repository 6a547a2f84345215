// The cost model: each phase's work as counts, times constants fit to
// measured runs (cost_fit.hpp, written by bench/fit_cost_model.py from
// bench/cost_grid's JSON). The forms follow what each phase does:
// - photon tracing: a ray per emitted photon and one per stored bounce, each
//   costing more as the BVH deepens (log of the triangles);
// - kd-trees: n log n in the photons stored;
// - irradiance precompute: a k-NN query at every stride-th global photon;
// - a frame: camera samples (the adaptive pass's share fit), each a path
//   whose cost also grows with the BVH's depth; the first frame of a build
//   also fills the gather records it reads.
#include <photonmap/cost.hpp>

#include "cost_fit.hpp"
#include <photonmap/scene.hpp>

#include <algorithm>
#include <cmath>
#include <thread>

namespace pm {

namespace {

// Hardware threads the work spreads over; the fit was made at kFitThreads.
double thread_factor(ThreadSettings threads) {
    const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
    const double t = threads.threads > 0 ? std::min<double>(threads.threads, hw) : double(hw);
    return detail::fit::kFitThreads / t;
}

// Relative cost of a ray against the BVH of `triangles` (1 at 1000).
double ray_depth(std::size_t triangles) {
    return 1.0 + detail::fit::kRayLogTriangles * std::log2(std::max(1.0, double(triangles) / 1000.0));
}

double n_log_n(double n) { return n > 1.0 ? n * std::log2(n) : 0.0; }

} // namespace

CostBounds cost_bounds() {
    return {detail::fit::kBoundBuildSeconds, detail::fit::kBoundBuildBytes, detail::fit::kBoundFrameSeconds,
            detail::fit::kBoundRmse};
}

BuildCost estimate_build(const WorkProfile& work, const PhotonSettings& photons, ThreadSettings threads) {
    namespace f = detail::fit;
    BuildCost b;
    const double eg = work.global_map ? double(photons.global_photons) : 0.0;
    const double ec = work.caustic_map ? double(photons.caustic_photons) : 0.0;
    const double sg = eg * work.global_stored_per_emitted, sc = ec * work.caustic_stored_per_emitted;
    b.global_stored = std::uint64_t(std::llround(sg));
    b.caustic_stored = std::uint64_t(std::llround(sc));
    const double depth = ray_depth(work.triangles);
    const double stride = std::max(1, photons.irradiance_stride);
    const double tracing = depth * (f::kTraceEmitted * (eg + ec) + f::kTraceStored * (sg + sc));
    const double trees = f::kTreeNLogN * (n_log_n(sg) + n_log_n(sc) + n_log_n(sg / stride));
    const double irradiance = f::kIrradianceQuery * (sg / stride) * (double(photons.global_k) / 64.0);
    b.seconds = f::kBuildFixed + thread_factor(threads) * (tracing + trees + irradiance);
    b.map_bytes = std::size_t(f::kMapBytesFixed + f::kMapBytesGlobal * sg + f::kMapBytesCaustic * sc);
    // The traced photons of the larger map and its store exist at once.
    b.peak_bytes = std::size_t(double(b.map_bytes) + f::kPeakBytesPerTraced * std::max(sg, sc));
    return b;
}

FrameCost estimate_frame(const WorkProfile& work, const PhotonSettings& photons, const RenderSettings& render,
                         ThreadSettings threads) {
    namespace f = detail::fit;
    FrameCost fc;
    const double spp = std::max(1, render.spp);
    const double extra = std::max(0, render.max_spp - render.spp);
    // The adaptive pass refines more pixels the lower its threshold: a power
    // law fit over the presets' thresholds.
    const double threshold = std::max(1e-6, render.adaptive_error);
    const double refined = std::min(1.0, f::kRefinedShare * std::pow(0.02 / threshold, f::kRefinedExponent));
    fc.samples_per_pixel = spp + refined * extra;
    const double pixels = double(render.width) * double(render.height);
    const double depth = ray_depth(work.triangles);
    // What the camera sees first: glossy lobes take glossy_samples rays each,
    // mirrors and glass a specular chain, every further light a shadow ray
    // per hit, an environment its importance-sampled rays; a ray to the sky
    // costs little more than the environment's lookup.
    const double seen = std::max(0.0, 1.0 - work.camera_miss);
    const double lights = double(work.lights > 0 ? work.lights - 1 : 0);
    const double per_sample = f::kSampleSeconds * depth *
                              (seen + f::kSampleGloss * work.camera_glossy * double(render.glossy_samples) / 4.0 +
                               f::kSampleSpecular * work.camera_specular + f::kSampleLight * seen * lights +
                               f::kSampleEnvironment * (work.environment ? 1.0 : 0.0));
    fc.seconds = f::kFrameFixed + thread_factor(threads) * pixels * fc.samples_per_pixel * per_sample;
    const double sg = work.global_map ? double(photons.global_photons) * work.global_stored_per_emitted : 0.0;
    fc.cold_seconds = fc.seconds + thread_factor(threads) * f::kRecordFill * depth * sg;
    // Sampling noise falls with the samples; the maps' share stays.
    fc.rmse = std::sqrt(f::kRmseNoise / fc.samples_per_pixel + f::kRmseMaps);
    return fc;
}

CostEstimate estimate(const Scene& scene, const PhotonSettings& photons, const RenderSettings& render,
                      ThreadSettings threads) {
    const WorkProfile work = profile_work(scene, photons);
    return {estimate_build(work, photons, threads), estimate_frame(work, photons, render, threads)};
}

} // namespace pm
