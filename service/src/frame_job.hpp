#pragma once
// One frame request as a unit of work for the render queue: it owns its
// per-request state (a shared hold on the scene's assets, camera, settings)
// and hands back the encoded image with what each step cost.
#include "map_cache.hpp"
#include "query_params.hpp"

#include <photonmap/camera.hpp>
#include <photonmap/progress.hpp>
#include <photonmap/render.hpp>

#include <chrono>
#include <future>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace pmd {

// The requested layer is not part of this scene's frame (e.g. caustic in a
// scene without caustics): 409.
class LayerAbsent : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

struct FrameResult {
    std::string bytes;
    std::string content_type;     // image/png or image/x-exr
    std::string layers;           // comma-separated layers the frame has
    double queue_s = 0.0;         // waiting for a render worker
    double gather_s = 0.0;        // pm::render
    double encode_s = 0.0;        // PNG / EXR encoding
    pm::ErrorEstimate error;      // the frame's estimate of its RMSE (pixel-weighted over its bands)
    std::string stopped_by;       // pm::StopRule of the frame (the strictest of its bands)
    int rounds = 1;
    double mean_spp = 0.0;
    int slices = 1;               // bands it was rendered in
};

struct FrameJob {
    AssetsPtr assets;
    pm::Camera camera;
    pm::RenderSettings settings;
    pm::Layer layer = pm::Layer::combined;
    ImageFormat format = ImageFormat::png;
    float exposure = 1.0f;
    pm::ToneCurve tone = pm::ToneCurve::clip;
    bool aux_layers = false;
    std::string scene_id;                  // for the EXR header
    std::optional<pm::PixelRegion> region; // a tile of the frame
    pm::ThreadSettings threads;

    double target_error = 0.0;             // stopping rules (pm::RenderOptions)
    double time_budget = 0.0;
    // The whole frame's predicted seconds; it is rendered in bands of rows
    // predicted at about slice_seconds each, one render-queue slice per band.
    double predicted_seconds = 0.0;
    double slice_seconds = 0.25;

    std::shared_ptr<pm::CancelToken> cancel = std::make_shared<pm::CancelToken>();
    std::chrono::steady_clock::time_point enqueued = std::chrono::steady_clock::now();
    std::promise<FrameResult> promise;

    // Renders and encodes at once; the outcome (or the exception) goes to `promise`.
    void run();
    // Renders the next band (the first call plans them); after the last
    // one, encodes and fulfils `promise`. Returns the predicted seconds of
    // the next band (negative when done) and of all that remains.
    std::pair<double, double> slice();
    double first_slice_seconds();

private:
    void plan_bands();
    std::vector<pm::PixelRegion> m_bands;
    std::size_t m_next = 0;
    pm::Frame m_frame;                     // the bands assembled (region-sized)
    double m_render_s = 0.0, m_queue_s = 0.0;
    int m_rounds = 1;
    pm::StopRule m_stop = pm::StopRule::samples;
    double m_noise2 = 0.0, m_map2 = 0.0, m_spp = 0.0;
    std::uint64_t m_probes = 0;
    bool m_planned = false;
};

// The render options of a job (region, threads, stopping rules, layers).
pm::RenderOptions render_options(const FrameJob& job);
// Encodes a rendered frame as the job asks (PNG layer or EXR). Throws LayerAbsent.
void encode_frame(const FrameJob& job, const pm::Frame& frame, FrameResult& out);
// Renders and encodes one frame (used by FrameJob::run). Throws LayerAbsent,
// pm::Cancelled, pm::SettingsError.
FrameResult render_frame(const FrameJob& job);

} // namespace pmd
