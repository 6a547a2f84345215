#pragma once
// Camera paths of a scene, persisted with the scene (SceneStore attachments,
// <id>/paths/<pid>@<tenant>.json, <pid>.json without tenants) and kept
// parsed in memory for the frame requests that read them (the most recent
// few: the rest are read again from disk). Paths are per tenant: one tenant
// never reads another's path, whatever its id. The path id is a content
// hash, so posting a path twice is idempotent. Thread-safe.
#include "camera_path.hpp"
#include "scene_store.hpp"

#include <deque>
#include <map>
#include <tuple>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>

namespace pmd {

class PathStore {
public:
    explicit PathStore(SceneStore& scenes) : m_scenes(scenes) {}

    // The stored text of a path and its id.
    static std::pair<std::string, std::string> serialize(const CameraPath& path);
    // True when the tenant has stored the path of this id.
    bool has(const std::string& scene_id, const std::string& tenant, const std::string& path_id);
    // Returns the path id, or nullopt when the scene is gone.
    std::optional<std::string> put(const std::string& scene_id, const std::string& tenant, const CameraPath& path);
    std::shared_ptr<const CameraPath> get(const std::string& scene_id, const std::string& tenant,
                                          const std::string& path_id);
    // Drops the parsed paths of a deleted scene.
    void forget_scene(const std::string& scene_id);

private:
    using Key = std::tuple<std::string, std::string, std::string>; // scene, tenant, path id
    void remember(const Key& key, std::shared_ptr<const CameraPath> path);

    SceneStore& m_scenes;
    std::mutex m_mutex;
    std::map<Key, std::shared_ptr<const CameraPath>> m_loaded;
    std::deque<Key> m_order; // oldest first: at most kMaxLoaded are kept parsed
    static constexpr std::size_t kMaxLoaded = 32;
};

} // namespace pmd
