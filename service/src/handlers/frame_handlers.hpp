#pragma once
#include "service_context.hpp"
#include "../query_params.hpp"

#include <photonmap/camera.hpp>
#include <photonmap/cost.hpp>

#include <optional>

namespace pmd {

// Checks the camera of a frame query against the stored scene: a look-at
// camera is built (QueryError when degenerate), a scene camera index is
// range-checked and left to the loaded scene (nullopt).
std::optional<pm::Camera> check_camera(const StoredScene& stored, const CameraSpec& spec);

// A frame's predicted cost: the model on the scene's stored profile,
// calibrated by the scene's earlier frames, with the query's stopping rules.
struct FramePrediction {
    bool known = false;          // the scene has a stored work profile
    pm::FrameCost cost;          // calibrated
    double model_seconds = 0.0;  // the model alone (what calibration compares with)
    double model_cold_seconds = 0.0;
    bool calibrated = false;
};
FramePrediction predict_frame(ServiceContext& ctx, const StoredScene& stored, const FrameQuery& query);

// The whole frame pipeline: wait for (or start) the build, queue the render,
// wait for it within the request timeout, answer the image with Server-Timing
// and X-Photonmap-Cache, its predicted seconds and its own error estimate.
// `path_camera`, when given, overrides the query's camera; `tenant` is
// charged the predicted work and gets its fair share of the render queue.
HttpResponse serve_frame(ServiceContext& ctx, const StoredScene& stored, const FrameQuery& query,
                         const std::optional<pm::Camera>& path_camera, const std::string& tenant);

} // namespace pmd
