#pragma once
// Camera paths: keyframes interpolated smoothly over a number of frames, or an
// explicit list of poses. Parsing is a pure function of the JSON text. The
// CLI (`photonmap render SCENE --path keys.json`), photonmapd's /paths and
// clients render a path with one set of photon maps (and its caches).
#include <photonmap/camera.hpp>
#include <photonmap/error.hpp>

#include <glm/vec3.hpp>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace pm {

struct Pose {
    glm::vec3 eye{0.0f, 0.0f, 1.0f};
    glm::vec3 target{0.0f};
    glm::vec3 up{0.0f, 1.0f, 0.0f};
    float yfov = 0.8f;           // full vertical field of view, radians

    Camera camera() const;       // throws SettingsError for a degenerate pose
};

struct CameraPath {
    std::vector<Pose> poses;     // one per frame
};

// A malformed path body; the message names the JSON path ("keyframes[2].eye").
class PathError : public Error {
public:
    using Error::Error;
};

// {"keyframes": [pose...], "frames": N}  or  {"poses": [pose...]}, where a pose
// is {"eye": [x,y,z], "target": [x,y,z], "up"?: [x,y,z], "yfov"?: radians}.
// Every resulting pose must make a valid camera. Throws PathError (also for
// text that is not JSON).
CameraPath parse_camera_path(const std::string& json_text, int max_frames);

// Uniform Catmull-Rom through eye and target (end keyframes repeated as the
// outer control points, so the path passes through every keyframe and starts
// and ends on the first and last), normalised lerp of up, linear yfov.
// Frame 0 is the first keyframe, frame `frames`-1 the last.
std::vector<Pose> interpolate_keyframes(const std::vector<Pose>& keyframes, int frames);

// Index of the camera in `cameras` that `c` equals up to float rounding (eye
// within 1e-6 of its distance from the origin or 1e-6 m, view and up
// directions within 1e-6 rad, yfov within 1e-6 rad), if any. A pose that only
// rounding separates from a scene camera (its published eye/target, an orbit
// starting there) then renders exactly that camera: the difference is far
// below a pixel (1e-6 rad is 1/1000 of a pixel at 512 px) but would change the
// frame's bits.
std::optional<std::size_t> matching_camera(const std::vector<Camera>& cameras, const Camera& c);

// The camera a path frame renders: the scene camera it matches, else its own.
Camera path_camera(const std::vector<Camera>& scene_cameras, const Pose& pose);

// [{eye, target, up, yfov}, ...] and back (a stored path).
std::string camera_path_to_json(const CameraPath& path);
CameraPath camera_path_from_json(const std::string& json_text); // throws PathError

} // namespace pm
