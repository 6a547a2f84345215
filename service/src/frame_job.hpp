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

    std::shared_ptr<pm::CancelToken> cancel = std::make_shared<pm::CancelToken>();
    std::chrono::steady_clock::time_point enqueued = std::chrono::steady_clock::now();
    std::promise<FrameResult> promise;

    // Renders and encodes; the outcome (or the exception) goes to `promise`.
    void run();
};

// Renders and encodes one frame (used by FrameJob::run). Throws LayerAbsent,
// pm::Cancelled, pm::SettingsError.
FrameResult render_frame(const FrameJob& job);

} // namespace pmd
