#include <photonmap/camera_path.hpp>

#include <photonmap/error.hpp>

#include <nlohmann/json.hpp>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>
#include <glm/ext/vector_double3.hpp>

#include <algorithm>
#include <cmath>

namespace pm {

namespace {

glm::vec3 vec3_at(const nlohmann::json& obj, const char* key, const std::string& where, const glm::vec3* fallback) {
    const auto it = obj.find(key);
    if (it == obj.end()) {
        if (fallback) return *fallback;
        throw PathError(where + "." + key + ": required");
    }
    if (!it->is_array() || it->size() != 3) throw PathError(where + "." + key + ": expected [x, y, z]");
    glm::vec3 v;
    for (int i = 0; i < 3; ++i) {
        const nlohmann::json& c = (*it)[std::size_t(i)];
        if (!c.is_number()) throw PathError(where + "." + key + ": expected numbers");
        const double d = c.get<double>();
        if (!std::isfinite(d) || std::fabs(d) > 1e30) throw PathError(where + "." + key + ": not a finite number");
        v[i] = float(d);
    }
    return v;
}

Pose pose_from_json(const nlohmann::json& j, const std::string& where) {
    if (!j.is_object()) throw PathError(where + ": expected an object {eye, target, up, yfov}");
    for (const auto& [k, v] : j.items())
        if (k != "eye" && k != "target" && k != "up" && k != "yfov" && k != "name")
            throw PathError(where + ": unknown key '" + k + "'"); // "name": a camera_poses entry as given
    Pose p;
    const glm::vec3 default_up(0.0f, 1.0f, 0.0f);
    p.eye = vec3_at(j, "eye", where, nullptr);
    p.target = vec3_at(j, "target", where, nullptr);
    p.up = vec3_at(j, "up", where, &default_up);
    if (const auto it = j.find("yfov"); it != j.end()) {
        if (!it->is_number()) throw PathError(where + ".yfov: expected a number (radians)");
        const double y = it->get<double>();
        if (!(y > 0.0 && y < 3.14159)) throw PathError(where + ".yfov: must be in (0, pi) radians");
        p.yfov = float(y);
    }
    return p;
}

std::vector<Pose> poses_from_json(const nlohmann::json& body, const char* key) {
    const nlohmann::json& list = body.at(key);
    if (!list.is_array() || list.empty()) throw PathError(std::string(key) + ": expected a non-empty array");
    std::vector<Pose> out;
    for (std::size_t i = 0; i < list.size(); ++i)
        out.push_back(pose_from_json(list[i], std::string(key) + "[" + std::to_string(i) + "]"));
    return out;
}

glm::vec3 catmull_rom(const glm::vec3& p0, const glm::vec3& p1, const glm::vec3& p2, const glm::vec3& p3, float t) {
    const float t2 = t * t, t3 = t2 * t;
    return 0.5f * (2.0f * p1 + (p2 - p0) * t + (2.0f * p0 - 5.0f * p1 + 4.0f * p2 - p3) * t2 +
                   (-p0 + 3.0f * p1 - 3.0f * p2 + p3) * t3);
}

} // namespace

Camera Pose::camera() const { return Camera::look_at(eye, target, up, yfov); }

Camera path_camera(const std::vector<Camera>& scene_cameras, const Pose& pose) {
    const Camera c = pose.camera();
    if (const auto i = matching_camera(scene_cameras, c)) return scene_cameras[*i];
    return c;
}

std::optional<std::size_t> matching_camera(const std::vector<Camera>& cameras, const Camera& c) {
    constexpr double kTolerance = 1e-6;
    auto sin_angle = [](const glm::vec3& a, const glm::vec3& b) { // both unit length
        const glm::dvec3 x = glm::cross(glm::dvec3(a), glm::dvec3(b));
        return glm::dot(glm::dvec3(a), glm::dvec3(b)) > 0.0 ? glm::length(x) : 1.0;
    };
    for (std::size_t i = 0; i < cameras.size(); ++i) {
        const Camera& s = cameras[i];
        const double scale = std::max(1.0, double(glm::length(s.eye)));
        if (glm::length(glm::dvec3(c.eye) - glm::dvec3(s.eye)) <= kTolerance * scale &&
            sin_angle(c.forward, s.forward) <= kTolerance && sin_angle(c.up, s.up) <= kTolerance &&
            std::abs(double(c.yfov) - double(s.yfov)) <= kTolerance)
            return i;
    }
    return std::nullopt;
}

std::vector<Pose> interpolate_keyframes(const std::vector<Pose>& keys, int frames) {
    std::vector<Pose> out;
    if (keys.empty() || frames <= 0) return out;
    const int n = int(keys.size());
    out.reserve(std::size_t(frames));
    for (int f = 0; f < frames; ++f) {
        if (n == 1 || frames == 1) {
            out.push_back(keys[0]);
            continue;
        }
        // Global parameter in [0, n-1]; segment s runs from key s to key s+1.
        const double u = double(f) / double(frames - 1) * double(n - 1);
        const int s = std::min(int(std::floor(u)), n - 2);
        const float t = float(u - double(s));
        const Pose& k0 = keys[std::size_t(std::max(s - 1, 0))];
        const Pose& k1 = keys[std::size_t(s)];
        const Pose& k2 = keys[std::size_t(s + 1)];
        const Pose& k3 = keys[std::size_t(std::min(s + 2, n - 1))];
        Pose p;
        p.eye = catmull_rom(k0.eye, k1.eye, k2.eye, k3.eye, t);
        p.target = catmull_rom(k0.target, k1.target, k2.target, k3.target, t);
        const glm::vec3 up = (1.0f - t) * k1.up + t * k2.up;
        p.up = glm::length(up) > 1e-6f ? glm::normalize(up) : k1.up;
        p.yfov = (1.0f - t) * k1.yfov + t * k2.yfov;
        if (t == 0.0f) p = k1;                // exactly on a keyframe: free of rounding
        if (f == frames - 1) p = keys.back();
        out.push_back(p);
    }
    return out;
}

namespace {

nlohmann::json parse_text(const std::string& text) {
    try {
        return nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception& e) {
        throw PathError(std::string("camera path: invalid JSON: ") + e.what());
    }
}

CameraPath parse_camera_path_json(const nlohmann::json& body, int max_frames) {
    if (!body.is_object()) throw PathError("expected a JSON object with \"keyframes\" and \"frames\", or \"poses\"");
    for (const auto& [k, v] : body.items())
        if (k != "keyframes" && k != "frames" && k != "poses") throw PathError("unknown key '" + k + "'");
    const bool has_keys = body.contains("keyframes"), has_poses = body.contains("poses");
    if (has_keys == has_poses) throw PathError("give either \"keyframes\" (with \"frames\") or \"poses\"");

    CameraPath path;
    if (has_keys) {
        const auto frames = body.find("frames");
        if (frames == body.end()) throw PathError("frames: required with keyframes");
        if (!frames->is_number_integer()) throw PathError("frames: expected an integer");
        const long long n = frames->get<long long>();
        if (n < 1 || n > max_frames)
            throw PathError("frames: must be in [1, " + std::to_string(max_frames) + "] (--max-path-frames)");
        const std::vector<Pose> keys = poses_from_json(body, "keyframes");
        if (keys.size() > std::size_t(max_frames)) throw PathError("keyframes: more keyframes than the frame limit");
        path.poses = interpolate_keyframes(keys, int(n));
    } else {
        path.poses = poses_from_json(body, "poses");
        if (path.poses.size() > std::size_t(max_frames))
            throw PathError("poses: more than " + std::to_string(max_frames) + " poses (--max-path-frames)");
        if (const auto frames = body.find("frames"); frames != body.end())
            if (!frames->is_number_integer() || frames->get<long long>() != (long long)path.poses.size())
                throw PathError("frames: must equal the number of poses when poses are given");
    }
    for (std::size_t i = 0; i < path.poses.size(); ++i) {
        try {
            (void)path.poses[i].camera();
        } catch (const SettingsError& e) {
            throw PathError("frame " + std::to_string(i) + ": " + e.what());
        }
    }
    return path;
}

} // namespace

CameraPath parse_camera_path(const std::string& json_text, int max_frames) {
    return parse_camera_path_json(parse_text(json_text), max_frames);
}

namespace {

nlohmann::json pose_json(const Pose& p) {
    auto v = [](const glm::vec3& x) { return nlohmann::json::array({x.x, x.y, x.z}); };
    return {{"eye", v(p.eye)}, {"target", v(p.target)}, {"up", v(p.up)}, {"yfov", p.yfov}};
}

} // namespace

std::string camera_path_to_json(const CameraPath& path) {
    nlohmann::json poses = nlohmann::json::array();
    for (const Pose& p : path.poses) poses.push_back(pose_json(p));
    return poses.dump();
}

CameraPath camera_path_from_json(const std::string& json_text) {
    CameraPath path;
    path.poses = poses_from_json(nlohmann::json{{"poses", parse_text(json_text)}}, "poses");
    return path;
}

} // namespace pm
