#include "scene_store.hpp"

#include <photonmap/settings_io.hpp>

#include <algorithm>
#include <fstream>
#include <random>
#include <stdexcept>

namespace pmd {

namespace fs = std::filesystem;

namespace {

void write_file(const fs::path& file, const void* data, std::size_t n) {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + file.string());
    out.write(static_cast<const char*>(data), std::streamsize(n));
    out.flush();
    if (!out) throw std::runtime_error("write failed: " + file.string());
}

std::string read_text(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    if (!in) throw std::runtime_error("cannot read " + file.string());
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
            {"summary", s.summary},
            {"upload_bytes", s.upload_bytes},
            {"created", s.created},
            {"format_version", 1}};
}

StoredScene from_json(const nlohmann::json& j) {
    StoredScene s;
    s.id = j.at("id").get<std::string>();
    s.photon_settings = pm::photon_settings_from_json(j.at("photon_settings").dump());
    s.summary = j.at("summary");
    s.upload_bytes = j.at("upload_bytes").get<std::size_t>();
    s.created = j.value("created", "");
    return s;
}

bool plain_name(const std::string& name) {
    return !name.empty() && name.size() < 128 && name.find_first_of("/\\") == std::string::npos && name != "." &&
           name != ".." && name[0] != '.';
}

} // namespace

bool is_valid_id(const std::string& id) {
    return id.size() == 16 && std::all_of(id.begin(), id.end(), [](char c) {
               return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f');
           });
}

SceneStore::SceneStore(fs::path data_dir) : m_root(std::move(data_dir) / "scenes") {
    fs::create_directories(m_root);
    for (const fs::directory_entry& e : fs::directory_iterator(m_root)) {
        const std::string name = e.path().filename().string();
        if (!e.is_directory()) continue;
        if (!is_valid_id(name)) {
            // Leftovers of an interrupted upload or delete.
            if (name.rfind(".tmp-", 0) == 0 || name.rfind(".trash-", 0) == 0) {
                std::error_code ec;
                fs::remove_all(e.path(), ec);
            }
            continue;
        }
        try {
            StoredScene s = from_json(nlohmann::json::parse(read_text(e.path() / "scene.json")));
            if (s.id != name) throw std::runtime_error("id mismatch");
            if (!fs::exists(e.path() / "scene.bin")) throw std::runtime_error("scene.bin missing");
            m_index.emplace(name, std::move(s));
        } catch (const std::exception& ex) {
            m_warnings.push_back("skipping stored scene " + name + ": " + ex.what());
        }
    }
}

fs::path SceneStore::dir_of(const std::string& id) const {
    if (!is_valid_id(id)) throw std::invalid_argument("invalid scene id");
    return m_root / id;
}

bool SceneStore::put(const StoredScene& scene, std::span<const unsigned char> bytes) {
    std::lock_guard lock(m_mutex);
    if (m_index.count(scene.id)) return false;
    const fs::path tmp = m_root / (".tmp-" + unique_suffix());
    try {
        fs::create_directories(tmp / "paths");
        write_file(tmp / "scene.bin", bytes.data(), bytes.size());
        const std::string meta = to_json(scene).dump(2);
        write_file(tmp / "scene.json", meta.data(), meta.size());
        fs::rename(tmp, dir_of(scene.id));
    } catch (...) {
        std::error_code ec;
        fs::remove_all(tmp, ec);
        throw;
    }
    m_index.emplace(scene.id, scene);
    return true;
}

std::optional<StoredScene> SceneStore::get(const std::string& id) const {
    std::lock_guard lock(m_mutex);
    const auto it = m_index.find(id);
    if (it == m_index.end()) return std::nullopt;
    return it->second;
}

std::vector<StoredScene> SceneStore::list() const {
    std::vector<StoredScene> out;
    {
        std::lock_guard lock(m_mutex);
        for (const auto& [id, s] : m_index) out.push_back(s);
    }
    std::stable_sort(out.begin(), out.end(), [](const StoredScene& a, const StoredScene& b) { return a.created < b.created; });
    return out;
}

std::size_t SceneStore::size() const {
    std::lock_guard lock(m_mutex);
    return m_index.size();
}

std::vector<unsigned char> SceneStore::read_bytes(const std::string& id) const {
    fs::path file;
    {
        std::lock_guard lock(m_mutex);
        if (!m_index.count(id)) throw std::runtime_error("scene " + id + " is not stored");
        file = dir_of(id) / "scene.bin";
    }
    std::ifstream in(file, std::ios::binary);
    if (!in) throw std::runtime_error("cannot read the stored scene " + id);
    return std::vector<unsigned char>(std::istreambuf_iterator<char>(in), {});
}

bool SceneStore::remove(const std::string& id) {
    fs::path trash;
    {
        std::lock_guard lock(m_mutex);
        if (!m_index.erase(id)) return false;
        trash = m_root / (".trash-" + unique_suffix());
        fs::rename(dir_of(id), trash);
    }
    std::error_code ec;
    fs::remove_all(trash, ec); // outside the lock: may take a while
    return true;
}

bool SceneStore::write_attachment(const std::string& id, const std::string& name, const std::string& content) {
    if (!plain_name(name)) throw std::invalid_argument("invalid attachment name");
    std::lock_guard lock(m_mutex);
    if (!m_index.count(id)) return false;
    const fs::path dir = dir_of(id) / "paths";
    fs::create_directories(dir);
    const fs::path tmp = dir / (".tmp-" + unique_suffix());
    write_file(tmp, content.data(), content.size());
    fs::rename(tmp, dir / name);
    return true;
}

std::optional<std::string> SceneStore::read_attachment(const std::string& id, const std::string& name) const {
    if (!plain_name(name)) return std::nullopt;
    std::lock_guard lock(m_mutex);
    if (!m_index.count(id)) return std::nullopt;
    const fs::path file = dir_of(id) / "paths" / name;
    std::error_code ec;
    if (!fs::exists(file, ec)) return std::nullopt;
    return read_text(file);
}

} // namespace pmd
