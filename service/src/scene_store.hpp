#pragma once
// Uploaded scenes persisted in the data directory, so that a restart loses
// none: <data>/scenes/<id>/scene.bin (the upload as sent) and scene.json (its
// photon settings and the analysis done at upload), plus attachments such as
// camera paths. Thread-safe.
//
// The directory may be shared by several replicas (a ReadWriteMany volume):
//  - a scene another replica stored is found on first use (get() looks on
//    disk when the id is not indexed), and one it deleted disappears (get()
//    checks the directory is still there);
//  - writes go to a temporary name renamed into place, so nobody ever sees a
//    half-written scene; two writers of the same id (the id is a content
//    hash, so they write the same bytes) both succeed, the second finds the
//    first's directory and keeps it;
//  - scene.bin is checked against its id (the content hash) whenever it is
//    read; a mismatch marks the scene corrupt until a re-upload repairs it;
//  - an unreadable scene.json cannot be repaired (the settings that make the
//    id are lost): the directory is removed, so a re-upload stores it afresh;
//  - a data directory that cannot be written (read-only, full) raises
//    StoreUnavailable, whose message names no server path, and shows in
//    write_problem() until a write succeeds again.
#include "scene_lighting.hpp"

#include <nlohmann/json.hpp>
#include <photonmap/settings.hpp>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <mutex>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace pmd {

struct StoredScene {
    std::string id;
    pm::PhotonSettings photon_settings;
    SceneLighting lighting;        // environment / default_light parameters of the upload
    nlohmann::json summary;        // effects, cameras, triangles, lights, warnings (scene_summary.hpp)
    std::size_t upload_bytes = 0;
    std::string created;           // ISO 8601 UTC
    std::string name;              // the uploader's name for it (first upload's); may be empty
    std::string corrupt;           // why scene.bin fails its content hash; empty when sound
};

// What changes when an attachment is rewritten (by this replica or another).
struct AttachmentVersion {
    std::int64_t mtime_ns = 0;
    std::uint64_t size = 0;
    bool operator==(const AttachmentVersion&) const = default;
};

// The data directory cannot be written (EROFS, ENOSPC, EDQUOT, EACCES...):
// 507 for the client. The message names the cause, never a path.
class StoreUnavailable : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// The stored bytes no longer match the scene's id.
class StoreCorrupt : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

class SceneStore {
public:
    // Creates the directory if needed, removes stale temporary files and
    // indexes the scenes already there; what it removed or could not read is
    // reported in startup_warnings().
    explicit SceneStore(std::filesystem::path data_dir);

    // Stores a scene; returns true when it wrote it (new, or a corrupt copy
    // repaired), false when a sound copy was already stored (by this replica
    // or another). Throws StoreUnavailable. `attachments` (name -> content)
    // are written with a new scene, inside the same atomic rename: a scene
    // directory never appears without them (the owners file); they are not
    // written when the scene was there already.
    bool put(const StoredScene& scene, std::span<const unsigned char> bytes,
             const std::map<std::string, std::string>& attachments = {});
    std::optional<StoredScene> get(const std::string& id);
    // Whether the scene is stored, at the cost of one stat and without
    // copying its record (so an answer for a scene that exists costs the
    // same as for one that does not).
    bool contains(const std::string& id);
    std::vector<StoredScene> list();  // oldest first; rescans the directory
    std::size_t size() const;         // indexed now
    // The upload's bytes, verified against the id; throws StoreCorrupt on a
    // mismatch (and marks the scene corrupt), std::runtime_error when gone.
    std::vector<unsigned char> read_bytes(const std::string& id);
    // Removes the scene and its attachments; false when unknown (also when
    // another replica removed it first). Throws StoreUnavailable.
    bool remove(const std::string& id);

    // Small named files kept with a scene (camera paths). `name` must be a
    // plain file name. write_attachment returns false when the scene is gone
    // and throws StoreUnavailable.
    bool write_attachment(const std::string& id, const std::string& name, const std::string& content);
    std::optional<std::string> read_attachment(const std::string& id, const std::string& name);
    // One stat of the attachment: nullopt when it (or the scene) is absent.
    std::optional<AttachmentVersion> attachment_version(const std::string& id, const std::string& name) const;
    // The scene's attachments and their sizes (temporaries left out).
    std::vector<std::pair<std::string, std::uint64_t>> attachments(const std::string& id) const;
    // Removes one attachment; false when it was not there.
    bool remove_attachment(const std::string& id, const std::string& name);

    // Why writes fail now (empty: they do not). Re-probes the directory while
    // a problem is recorded, writing as many bytes as the write that failed
    // (up to 1 MiB), so a remount or freed space clears it.
    std::string write_problem();

    const std::filesystem::path& root() const { return m_root; }
    const std::vector<std::string>& startup_warnings() const { return m_warnings; }

private:
    std::filesystem::path dir_of(const std::string& id) const;
    // Reads <id>/ from disk: nullopt when absent; throws on an unreadable scene.json.
    std::optional<StoredScene> load_dir(const std::string& id) const;
    void discard_dir(const std::string& id, const std::string& why);
    [[noreturn]] void unavailable(const std::error_code& ec, std::size_t bytes);
    void wrote_ok();

    std::filesystem::path m_root; // <data>/scenes
    mutable std::mutex m_mutex;
    std::map<std::string, StoredScene> m_index;
    std::vector<std::string> m_warnings;
    std::string m_write_problem;
    std::size_t m_probe_bytes = 0; // the failed write's size (capped): what the re-probe writes
};

// True for the ids this service hands out (16 lower-case hex digits); checked
// before any id reaches a file name.
bool is_valid_id(const std::string& id);

} // namespace pmd
