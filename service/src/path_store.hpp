#pragma once
// Camera paths of a scene, persisted with the scene (SceneStore attachments,
// <id>/paths/<pid>.json) and kept parsed in memory for the frame requests that
// read them. The path id is a content hash, so posting a path twice is
// idempotent. Thread-safe.
#include "camera_path.hpp"
#include "scene_store.hpp"

#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>

namespace pmd {

class PathStore {
public:
    explicit PathStore(SceneStore& scenes) : m_scenes(scenes) {}

    // Returns the path id, or nullopt when the scene is gone.
    std::optional<std::string> put(const std::string& scene_id, const CameraPath& path);
    std::shared_ptr<const CameraPath> get(const std::string& scene_id, const std::string& path_id);
    // Drops the parsed paths of a deleted scene.
    void forget_scene(const std::string& scene_id);

private:
    SceneStore& m_scenes;
    std::mutex m_mutex;
    std::map<std::pair<std::string, std::string>, std::shared_ptr<const CameraPath>> m_loaded;
};

} // namespace pmd
