#pragma once
// Uploaded scenes persisted in the data directory, so that a restart loses
// none: <data>/scenes/<id>/scene.bin (the upload as sent) and scene.json (its
// photon settings and the analysis done at upload), plus attachments such as
// camera paths. Writes go to a temporary directory renamed into place, so a
// crash never leaves a half-written scene. Thread-safe.
#include <nlohmann/json.hpp>
#include <photonmap/settings.hpp>

#include <cstddef>
#include <filesystem>
#include <map>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace pmd {

struct StoredScene {
    std::string id;
    pm::PhotonSettings photon_settings;
    nlohmann::json summary;        // effects, cameras, triangles, lights, warnings (scene_summary.hpp)
    std::size_t upload_bytes = 0;
    std::string created;           // ISO 8601 UTC
};

class SceneStore {
public:
    // Creates the directory if needed and indexes the scenes already there;
    // unreadable entries are skipped and reported in startup_warnings().
    explicit SceneStore(std::filesystem::path data_dir);

    // Stores a new scene; returns false (and writes nothing) when the id exists.
    bool put(const StoredScene& scene, std::span<const unsigned char> bytes);
    std::optional<StoredScene> get(const std::string& id) const;
    std::vector<StoredScene> list() const;  // oldest first
    std::size_t size() const;
    // The upload's bytes; throws std::runtime_error when unreadable or gone.
    std::vector<unsigned char> read_bytes(const std::string& id) const;
    // Removes the scene and its attachments; false when unknown.
    bool remove(const std::string& id);

    // Small named files kept with a scene (camera paths). `name` must be a
    // plain file name. write_attachment returns false when the scene is gone.
    bool write_attachment(const std::string& id, const std::string& name, const std::string& content);
    std::optional<std::string> read_attachment(const std::string& id, const std::string& name) const;

    const std::filesystem::path& root() const { return m_root; }
    const std::vector<std::string>& startup_warnings() const { return m_warnings; }

private:
    std::filesystem::path dir_of(const std::string& id) const;

    std::filesystem::path m_root; // <data>/scenes
    mutable std::mutex m_mutex;
    std::map<std::string, StoredScene> m_index;
    std::vector<std::string> m_warnings;
};

// True for the ids this service hands out (16 lower-case hex digits); checked
// before any id reaches a file name.
bool is_valid_id(const std::string& id);

} // namespace pmd
