#pragma once
// Camera paths live in the library (photonmap/camera_path.hpp); the service
// speaks nlohmann::json, so these adapters take and give parsed JSON.
#include <photonmap/camera_path.hpp>

#include <nlohmann/json.hpp>

namespace pmd {

using pm::CameraPath;
using pm::interpolate_keyframes;
using pm::matching_camera;
using pm::PathError;
using pm::Pose;

inline CameraPath parse_camera_path(const nlohmann::json& body, int max_frames) {
    return pm::parse_camera_path(body.dump(), max_frames);
}
inline nlohmann::json to_json(const CameraPath& path) { return nlohmann::json::parse(pm::camera_path_to_json(path)); }
inline CameraPath camera_path_from_json(const nlohmann::json& j) { return pm::camera_path_from_json(j.dump()); }

} // namespace pmd
