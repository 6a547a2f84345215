#include "path_store.hpp"
#include "content_hash.hpp"

#include <nlohmann/json.hpp>

namespace pmd {

std::optional<std::string> PathStore::put(const std::string& scene_id, const CameraPath& path) {
    const std::string text = to_json(path).dump();
    const std::string pid = path_id(text);
    if (!m_scenes.write_attachment(scene_id, pid + ".json", text)) return std::nullopt;
    std::lock_guard lock(m_mutex);
    m_loaded[{scene_id, pid}] = std::make_shared<const CameraPath>(path);
    return pid;
}

std::shared_ptr<const CameraPath> PathStore::get(const std::string& scene_id, const std::string& pid) {
    if (!is_valid_id(scene_id) || !is_valid_id(pid)) return nullptr;
    {
        std::lock_guard lock(m_mutex);
        const auto it = m_loaded.find({scene_id, pid});
        if (it != m_loaded.end()) return it->second;
    }
    // Not seen since start-up: read it from the data directory.
    const std::optional<std::string> text = m_scenes.read_attachment(scene_id, pid + ".json");
    if (!text) return nullptr;
    auto path = std::make_shared<const CameraPath>(camera_path_from_json(nlohmann::json::parse(*text)));
    std::lock_guard lock(m_mutex);
    return m_loaded.emplace(std::pair{scene_id, pid}, path).first->second;
}

void PathStore::forget_scene(const std::string& scene_id) {
    std::lock_guard lock(m_mutex);
    for (auto it = m_loaded.begin(); it != m_loaded.end();)
        it = it->first.first == scene_id ? m_loaded.erase(it) : std::next(it);
}

} // namespace pmd
