#include "path_store.hpp"
#include "content_hash.hpp"
#include "tenants.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>

namespace pmd {

std::pair<std::string, std::string> PathStore::serialize(const CameraPath& path) {
    std::string text = to_json(path).dump();
    std::string pid = path_id(text);
    return {std::move(text), std::move(pid)};
}

void PathStore::remember(const Key& key, std::shared_ptr<const CameraPath> path) {
    if (m_loaded.insert_or_assign(key, std::move(path)).second) m_order.push_back(key);
    while (m_order.size() > kMaxLoaded) {
        m_loaded.erase(m_order.front());
        m_order.pop_front();
    }
}

bool PathStore::has(const std::string& scene_id, const std::string& tenant, const std::string& pid) {
    return m_scenes.attachment_version(scene_id, Tenants::path_attachment(pid, tenant)).has_value();
}

std::optional<std::string> PathStore::put(const std::string& scene_id, const std::string& tenant,
                                          const CameraPath& path) {
    const auto [text, pid] = serialize(path);
    if (!m_scenes.write_attachment(scene_id, Tenants::path_attachment(pid, tenant), text)) return std::nullopt;
    std::lock_guard lock(m_mutex);
    remember({scene_id, tenant, pid}, std::make_shared<const CameraPath>(path));
    return pid;
}

std::shared_ptr<const CameraPath> PathStore::get(const std::string& scene_id, const std::string& tenant,
                                                 const std::string& pid) {
    if (!is_valid_id(scene_id) || !is_valid_id(pid)) return nullptr;
    const Key key{scene_id, tenant, pid};
    {
        std::lock_guard lock(m_mutex);
        const auto it = m_loaded.find(key);
        // Still on disk? (Removed with its tenant's ownership or by another replica.)
        if (it != m_loaded.end() && has(scene_id, tenant, pid)) return it->second;
    }
    // Not seen recently: read it from the data directory.
    const std::optional<std::string> text = m_scenes.read_attachment(scene_id, Tenants::path_attachment(pid, tenant));
    if (!text) return nullptr;
    auto path = std::make_shared<const CameraPath>(camera_path_from_json(nlohmann::json::parse(*text)));
    std::lock_guard lock(m_mutex);
    remember(key, path);
    return path;
}

void PathStore::forget_scene(const std::string& scene_id) {
    std::lock_guard lock(m_mutex);
    for (auto it = m_loaded.begin(); it != m_loaded.end();)
        it = std::get<0>(it->first) == scene_id ? m_loaded.erase(it) : std::next(it);
    m_order.erase(std::remove_if(m_order.begin(), m_order.end(),
                                 [&](const Key& k) { return std::get<0>(k) == scene_id; }),
                  m_order.end());
}

} // namespace pmd
