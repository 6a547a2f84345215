#pragma once
// Camera paths: keyframes interpolated smoothly over a number of frames, or an
// explicit list of poses. Parsing is a pure function of the JSON body.
#include <nlohmann/json_fwd.hpp>
#include <photonmap/camera.hpp>

#include <glm/vec3.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace pmd {

struct Pose {
    glm::vec3 eye{0.0f, 0.0f, 1.0f};
    glm::vec3 target{0.0f};
    glm::vec3 up{0.0f, 1.0f, 0.0f};
    float yfov = 0.8f;           // full vertical field of view, radians

    pm::Camera camera() const;   // throws pm::SettingsError for a degenerate pose
};

struct CameraPath {
    std::vector<Pose> poses;     // one per frame
};

// A malformed path body; the message names the JSON path ("keyframes[2].eye").
class PathError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// {"keyframes": [pose...], "frames": N}  or  {"poses": [pose...]}, where a pose
// is {"eye": [x,y,z], "target": [x,y,z], "up"?: [x,y,z], "yfov"?: radians}.
// Every resulting pose must make a valid camera. Throws PathError.
CameraPath parse_camera_path(const nlohmann::json& body, int max_frames);

// Uniform Catmull-Rom through eye and target (end keyframes repeated as the
// outer control points, so the path passes through every keyframe and starts
// and ends on the first and last), normalised lerp of up, linear yfov.
// Frame 0 is the first keyframe, frame `frames`-1 the last.
std::vector<Pose> interpolate_keyframes(const std::vector<Pose>& keyframes, int frames);

nlohmann::json to_json(const Pose& pose);
nlohmann::json to_json(const CameraPath& path);
// Reads the output of to_json(CameraPath) back (a stored path).
CameraPath camera_path_from_json(const nlohmann::json& j);

} // namespace pmd
