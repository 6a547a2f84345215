#include "scene_store.hpp"
#include "content_hash.hpp"

#include <photonmap/settings_io.hpp>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <fcntl.h>
#include <sys/stat.h>
#include <fstream>
#include <random>
#include <stdexcept>
#include <system_error>
#include <unistd.h>

namespace pmd {

namespace fs = std::filesystem;

namespace {

// Temporary files older than this at start-up were left by a crash; younger
// ones may be another replica's write in progress on a shared directory.
constexpr auto kStaleAge = std::chrono::minutes(5);

// POSIX I/O so that failures keep their errno (EROFS, ENOSPC, EDQUOT...).
std::error_code write_file(const fs::path& file, const void* data, std::size_t n) {
    const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) return {errno, std::generic_category()};
    const char* p = static_cast<const char*>(data);
    std::error_code ec;
    while (n > 0) {
        const ssize_t w = ::write(fd, p, n);
        if (w < 0) {
            if (errno == EINTR) continue;
            ec = {errno, std::generic_category()};
            break;
        }
        p += w;
        n -= std::size_t(w);
    }
    // Data on disk before the rename that publishes it (a crash never leaves
    // a named but empty scene.bin).
    if (!ec && ::fsync(fd) != 0) ec = {errno, std::generic_category()};
    if (::close(fd) != 0 && !ec) ec = {errno, std::generic_category()};
    return ec;
}

std::optional<std::string> read_text(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    if (!in) return std::nullopt;
    return std::string(std::istreambuf_iterator<char>(in), {});
}

std::string unique_suffix() {
    static std::mt19937_64 rng{std::random_device{}()};
    static std::mutex m;
    std::lock_guard lock(m);
    return std::to_string(rng());
}

nlohmann::json to_json(const StoredScene& s) {
    return {{"id", s.id},
            {"photon_settings", nlohmann::json::parse(pm::to_json(s.photon_settings))},
            {"lighting", to_json(s.lighting)},
            {"summary", s.summary},
            {"upload_bytes", s.upload_bytes},
            {"created", s.created},
            {"name", s.name},
            {"format_version", 1}};
}

StoredScene from_json(const nlohmann::json& j) {
    StoredScene s;
    s.id = j.at("id").get<std::string>();
    s.photon_settings = pm::photon_settings_from_json(j.at("photon_settings").dump());
    s.lighting = lighting_from_json(j.value("lighting", nlohmann::json::object()));
    s.summary = j.at("summary");
    s.upload_bytes = j.at("upload_bytes").get<std::size_t>();
    s.created = j.value("created", "");
    s.name = j.value("name", "");
    return s;
}

bool plain_name(const std::string& name) {
    return !name.empty() && name.size() < 128 && name.find_first_of("/\\") == std::string::npos && name != "." &&
           name != ".." && name[0] != '.';
}

bool is_temporary(const std::string& name) { return name.rfind(".tmp-", 0) == 0 || name.rfind(".trash-", 0) == 0; }

bool stale(const fs::path& p) {
    std::error_code ec;
    const auto t = fs::last_write_time(p, ec);
    return !ec && fs::file_time_type::clock::now() - t > kStaleAge;
}

// Removes stale temporaries directly inside `dir`; returns how many.
std::size_t clean_temporaries(const fs::path& dir) {
    std::size_t n = 0;
    std::error_code ec;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
        const std::string name = it->path().filename().string();
        if (name.find(".tmp-") == std::string::npos && !is_temporary(name)) continue;
        if (!stale(it->path())) continue;
        std::error_code rm;
        if (fs::remove_all(it->path(), rm) != static_cast<std::uintmax_t>(-1) && !rm) ++n;
    }
    return n;
}

// "the data directory is not writable (Read-only file system)": no path.
std::string describe(const std::error_code& ec) {
    return "the data directory cannot be written (" + ec.message() + ")";
}

} // namespace

bool is_valid_id(const std::string& id) {
    return id.size() == 16 && std::all_of(id.begin(), id.end(), [](char c) {
               return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f');
           });
}

SceneStore::SceneStore(fs::path data_dir) : m_root(std::move(data_dir) / "scenes") {
    fs::create_directories(m_root);
    std::size_t cleaned = clean_temporaries(m_root);
    for (const fs::directory_entry& e : fs::directory_iterator(m_root)) {
        const std::string name = e.path().filename().string();
        if (!e.is_directory() || !is_valid_id(name)) continue;
        cleaned += clean_temporaries(e.path()) + clean_temporaries(e.path() / "paths");
        try {
            if (std::optional<StoredScene> s = load_dir(name)) {
                if (!s->corrupt.empty()) m_warnings.push_back("stored scene " + name + " is corrupt: " + s->corrupt);
                m_index.emplace(name, std::move(*s));
            }
        } catch (const std::exception& ex) {
            discard_dir(name, ex.what());
        }
    }
    if (cleaned > 0) m_warnings.push_back("removed " + std::to_string(cleaned) + " stale temporary file(s)");
    // Report a read-only or full directory before the first upload fails.
    const fs::path probe = m_root / (".tmp-probe-" + unique_suffix());
    if (const std::error_code ec = write_file(probe, "ok", 2)) m_write_problem = describe(ec);
    std::error_code ignored;
    fs::remove(probe, ignored);
    if (!m_write_problem.empty()) m_warnings.push_back(m_write_problem);
}

fs::path SceneStore::dir_of(const std::string& id) const {
    if (!is_valid_id(id)) throw std::invalid_argument("invalid scene id");
    return m_root / id;
}

std::optional<StoredScene> SceneStore::load_dir(const std::string& id) const {
    const fs::path dir = dir_of(id);
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) return std::nullopt;
    const std::optional<std::string> meta = read_text(dir / "scene.json");
    if (!meta) {
        // A directory renamed into place always has its scene.json; without
        // one it is being removed by another replica.
        if (!fs::exists(dir, ec)) return std::nullopt;
        throw std::runtime_error("scene.json is missing");
    }
    StoredScene s;
    try {
        s = from_json(nlohmann::json::parse(*meta));
    } catch (const std::exception& e) {
        throw std::runtime_error(std::string("scene.json is unreadable: ") + e.what());
    }
    if (s.id != id) throw std::runtime_error("scene.json names another id (" + s.id + ")");
    const std::optional<std::string> bytes = read_text(dir / "scene.bin");
    if (!bytes) s.corrupt = "scene.bin is missing";
    else if (scene_id(std::span(reinterpret_cast<const unsigned char*>(bytes->data()), bytes->size()),
                      s.photon_settings, lighting_key(s.lighting)) != id)
        s.corrupt = "scene.bin does not match its content hash";
    return s;
}

void SceneStore::discard_dir(const std::string& id, const std::string& why) {
    const fs::path trash = m_root / (".trash-" + unique_suffix());
    std::error_code ec;
    fs::rename(dir_of(id), trash, ec);
    if (!ec) fs::remove_all(trash, ec);
    m_warnings.push_back("removed stored scene " + id + " (" + why + ")" +
                         (ec ? "; removal failed: " + ec.message() : std::string()));
}

void SceneStore::unavailable(const std::error_code& ec, std::size_t bytes) {
    m_write_problem = describe(ec);
    m_probe_bytes = std::min<std::size_t>(bytes, std::size_t(1) << 20);
    throw StoreUnavailable(m_write_problem);
}

void SceneStore::wrote_ok() { m_write_problem.clear(); }

bool SceneStore::put(const StoredScene& scene, std::span<const unsigned char> bytes,
                     const std::map<std::string, std::string>& attachments) {
    std::lock_guard lock(m_mutex);
    const fs::path dir = dir_of(scene.id);
    const auto known = m_index.find(scene.id);
    std::error_code ec;
    if (known != m_index.end() && known->second.corrupt.empty() && fs::exists(dir / "scene.json", ec)) return false;

    const fs::path tmp = m_root / (".tmp-" + unique_suffix());
    const std::string meta = to_json(scene).dump(2);
    auto fail = [&](const std::error_code& e) {
        std::error_code ignored;
        fs::remove_all(tmp, ignored);
        unavailable(e, bytes.size() + meta.size());
    };
    fs::create_directories(tmp / "paths", ec);
    if (ec) fail(ec);
    if ((ec = write_file(tmp / "scene.bin", bytes.data(), bytes.size()))) fail(ec);
    if ((ec = write_file(tmp / "scene.json", meta.data(), meta.size()))) fail(ec);
    for (const auto& [name, content] : attachments) {
        if (!plain_name(name)) throw std::invalid_argument("invalid attachment name");
        if ((ec = write_file(tmp / "paths" / name, content.data(), content.size()))) fail(ec);
    }
    fs::rename(tmp, dir, ec);
    if (!ec) {
        wrote_ok();
        m_index.insert_or_assign(scene.id, scene);
        return true;
    }
    if (ec != std::errc::directory_not_empty && ec != std::errc::file_exists) fail(ec);

    // The id's directory exists: another replica stored it meanwhile (the
    // same bytes, since the id is their hash), or a broken copy is there.
    std::optional<StoredScene> existing;
    try {
        existing = load_dir(scene.id);
    } catch (const std::exception&) {
        existing.reset(); // unreadable scene.json: repaired below
    }
    bool repaired = false;
    if (existing && existing->corrupt.empty()) {
        m_index.insert_or_assign(scene.id, *existing);
    } else {
        // Repair in place, file by file (each rename is atomic), so camera
        // paths stored with the scene survive and readers never see a gap.
        fs::rename(tmp / "scene.bin", dir / "scene.bin", ec);
        if (!ec) fs::rename(tmp / "scene.json", dir / "scene.json", ec);
        if (ec) fail(ec);
        m_index.insert_or_assign(scene.id, scene);
        repaired = true;
    }
    wrote_ok();
    fs::remove_all(tmp, ec);
    return repaired;
}

std::optional<StoredScene> SceneStore::get(const std::string& id) {
    if (!is_valid_id(id)) return std::nullopt;
    std::error_code ec;
    {
        std::lock_guard lock(m_mutex);
        const auto it = m_index.find(id);
        if (it != m_index.end()) {
            if (fs::exists(dir_of(id) / "scene.json", ec)) return it->second;
            m_index.erase(it); // deleted by another replica
            return std::nullopt;
        }
    }
    // Stored by another replica? (Read outside the lock: it hashes scene.bin.)
    std::optional<StoredScene> found;
    try {
        found = load_dir(id);
    } catch (const std::exception&) {
        return std::nullopt; // unreadable: a re-upload repairs it
    }
    if (!found) return std::nullopt;
    std::lock_guard lock(m_mutex);
    return m_index.emplace(id, std::move(*found)).first->second;
}

bool SceneStore::contains(const std::string& id) {
    if (!is_valid_id(id)) return false;
    std::error_code ec;
    // Indexed or not (another replica's), one stat: scene.json is there.
    return fs::exists(dir_of(id) / "scene.json", ec);
}

std::vector<StoredScene> SceneStore::list() {
    std::vector<std::string> ids;
    std::error_code ec;
    for (fs::directory_iterator it(m_root, ec), end; !ec && it != end; it.increment(ec)) {
        const std::string name = it->path().filename().string();
        if (is_valid_id(name)) ids.push_back(name);
    }
    {
        std::lock_guard lock(m_mutex);
        for (const auto& [id, s] : m_index) ids.push_back(id);
    }
    std::sort(ids.begin(), ids.end());
    ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
    std::vector<StoredScene> out;
    for (const std::string& id : ids)
        if (std::optional<StoredScene> s = get(id)) out.push_back(std::move(*s));
    std::stable_sort(out.begin(), out.end(), [](const StoredScene& a, const StoredScene& b) { return a.created < b.created; });
    return out;
}

std::size_t SceneStore::size() const {
    std::lock_guard lock(m_mutex);
    return m_index.size();
}

std::vector<unsigned char> SceneStore::read_bytes(const std::string& id) {
    std::optional<StoredScene> s = get(id);
    if (!s) throw std::runtime_error("scene " + id + " is not stored");
    if (!s->corrupt.empty()) throw StoreCorrupt("stored scene " + id + ": " + s->corrupt);
    std::optional<std::string> text = read_text(dir_of(id) / "scene.bin");
    std::string why;
    if (!text) why = "scene.bin is missing";
    else if (scene_id(std::span(reinterpret_cast<const unsigned char*>(text->data()), text->size()),
                      s->photon_settings, lighting_key(s->lighting)) != id)
        why = "scene.bin does not match its content hash";
    if (!why.empty()) {
        std::lock_guard lock(m_mutex);
        if (auto it = m_index.find(id); it != m_index.end()) it->second.corrupt = why;
        throw StoreCorrupt("stored scene " + id + ": " + why);
    }
    return std::vector<unsigned char>(text->begin(), text->end());
}

bool SceneStore::remove(const std::string& id) {
    fs::path trash;
    {
        std::lock_guard lock(m_mutex);
        trash = m_root / (".trash-" + unique_suffix());
        std::error_code ec;
        fs::rename(dir_of(id), trash, ec);
        if (ec == std::errc::no_such_file_or_directory) {
            m_index.erase(id);
            return false; // another replica was first
        }
        if (ec) unavailable(ec, 0); // still stored, still indexed
        m_index.erase(id);
        wrote_ok();
    }
    std::error_code ec;
    fs::remove_all(trash, ec); // outside the lock: may take a while
    return true;
}

bool SceneStore::write_attachment(const std::string& id, const std::string& name, const std::string& content) {
    if (!plain_name(name)) throw std::invalid_argument("invalid attachment name");
    if (!get(id)) return false;
    std::lock_guard lock(m_mutex);
    const fs::path dir = dir_of(id) / "paths";
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) {
        if (!fs::exists(dir_of(id), ec)) return false;
        unavailable(ec, content.size());
    }
    const fs::path tmp = dir / (".tmp-" + unique_suffix());
    ec = write_file(tmp, content.data(), content.size());
    if (!ec) fs::rename(tmp, dir / name, ec);
    if (ec) {
        std::error_code ignored;
        fs::remove(tmp, ignored); // never leave the temporary behind
        unavailable(ec, content.size());
    }
    wrote_ok();
    return true;
}

std::optional<std::string> SceneStore::read_attachment(const std::string& id, const std::string& name) {
    if (!plain_name(name) || !get(id)) return std::nullopt;
    return read_text(dir_of(id) / "paths" / name);
}

std::optional<AttachmentVersion> SceneStore::attachment_version(const std::string& id, const std::string& name) const {
    if (!is_valid_id(id) || !plain_name(name)) return std::nullopt;
    struct stat st {};
    const fs::path file = m_root / id / "paths" / name;
    if (::stat(file.c_str(), &st) != 0) return std::nullopt;
    return AttachmentVersion{std::int64_t(st.st_mtim.tv_sec) * 1'000'000'000 + st.st_mtim.tv_nsec,
                             std::uint64_t(st.st_size)};
}

std::vector<std::pair<std::string, std::uint64_t>> SceneStore::attachments(const std::string& id) const {
    std::vector<std::pair<std::string, std::uint64_t>> out;
    if (!is_valid_id(id)) return out;
    std::error_code ec;
    for (fs::directory_iterator it(m_root / id / "paths", ec), end; !ec && it != end; it.increment(ec)) {
        const std::string name = it->path().filename().string();
        if (!plain_name(name)) continue; // temporaries start with '.'
        std::error_code size_ec;
        const std::uintmax_t size = it->file_size(size_ec);
        if (!size_ec) out.emplace_back(name, std::uint64_t(size));
    }
    return out;
}

bool SceneStore::remove_attachment(const std::string& id, const std::string& name) {
    if (!is_valid_id(id) || !plain_name(name)) return false;
    std::lock_guard lock(m_mutex);
    std::error_code ec;
    return fs::remove(m_root / id / "paths" / name, ec) && !ec;
}

std::string SceneStore::write_problem() {
    std::lock_guard lock(m_mutex);
    if (m_write_problem.empty()) return {};
    const fs::path probe = m_root / (".tmp-probe-" + unique_suffix());
    const std::string payload(std::max<std::size_t>(m_probe_bytes, 2), 'x');
    const std::error_code ec = write_file(probe, payload.data(), payload.size());
    std::error_code ignored;
    fs::remove(probe, ignored);
    if (!ec) m_write_problem.clear();
    return m_write_problem;
}

} // namespace pmd
