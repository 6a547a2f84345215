#pragma once
#include "service_context.hpp"
#include "../query_params.hpp"

#include <photonmap/camera.hpp>

#include <optional>

namespace pmd {

// Checks the camera of a frame query against the stored scene: a look-at
// camera is built (QueryError when degenerate), a scene camera index is
// range-checked and left to the loaded scene (nullopt).
std::optional<pm::Camera> check_camera(const StoredScene& stored, const CameraSpec& spec);

// The whole frame pipeline: wait for (or start) the build, queue the render,
// wait for it within the request timeout, answer the image with Server-Timing
// and X-Photonmap-Cache. `path_camera`, when given, overrides the query's camera.
HttpResponse serve_frame(ServiceContext& ctx, const StoredScene& stored, const FrameQuery& query,
                         const std::optional<pm::Camera>& path_camera);

} // namespace pmd
