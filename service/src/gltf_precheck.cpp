#include "gltf_precheck.hpp"

#include <photonmap/error.hpp>

#include <nlohmann/json.hpp>

#include <cstring>
#include <vector>

#include <algorithm>
#include <cctype>

namespace pmd {

namespace {

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return s;
}

} // namespace

bool is_scene_media_type(const std::string& content_type) {
    std::string t = lower(content_type.substr(0, content_type.find(';')));
    t.erase(std::remove_if(t.begin(), t.end(), [](unsigned char c) { return std::isspace(c); }), t.end());
    return t.empty() || t == "model/gltf-binary" || t == "model/gltf+json" || t == "application/json" ||
           t == "application/octet-stream";
}

namespace {

std::uint32_t read_u32(const unsigned char* p) {
    return std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 | std::uint32_t(p[3]) << 24;
}

// The JSON text of a GLB (its first chunk, when the header is sound) or of a
// .gltf upload; a broken GLB yields nothing here and the library says why.
std::span<const unsigned char> json_part(std::span<const unsigned char> bytes, bool glb) {
    if (!glb) return bytes;
    if (bytes.size() < 20 || std::memcmp(bytes.data() + 16, "JSON", 4) != 0) return {};
    const std::uint64_t chunk = read_u32(bytes.data() + 12);
    if (chunk + 20 > bytes.size()) return {};
    return bytes.subspan(20, std::size_t(chunk));
}

std::uint64_t count_of(const nlohmann::json& accessors, const nlohmann::json& index) {
    if (!index.is_number_unsigned() || !accessors.is_array() || index.get<std::uint64_t>() >= accessors.size()) return 0;
    const nlohmann::json& a = accessors[index.get<std::size_t>()];
    const auto c = a.is_object() ? a.find("count") : a.end();
    return a.is_object() && c != a.end() && c->is_number_unsigned() ? c->get<std::uint64_t>() : 0;
}

std::uint64_t mesh_triangles(const nlohmann::json& accessors, const nlohmann::json& mesh) {
    if (!mesh.is_object() || !mesh.contains("primitives") || !mesh["primitives"].is_array()) return 0;
    std::uint64_t total = 0;
    for (const nlohmann::json& p : mesh["primitives"]) {
        if (!p.is_object()) continue;
        const int mode = p.contains("mode") && p["mode"].is_number_integer() ? p["mode"].get<int>() : 4;
        std::uint64_t n = 0;
        if (p.contains("indices")) n = count_of(accessors, p["indices"]);
        else if (p.contains("attributes") && p["attributes"].is_object() && p["attributes"].contains("POSITION"))
            n = count_of(accessors, p["attributes"]["POSITION"]);
        if (mode == 4) total += n / 3;
        else if ((mode == 5 || mode == 6) && n >= 3) total += n - 2;
    }
    return total;
}

// Each node has at most one parent (the validator refuses more), so a mesh is
// instanced once per node naming it: the sum over nodes bounds what loads.
std::uint64_t instanced_triangles(const nlohmann::json& doc) {
    const nlohmann::json none = nlohmann::json::array();
    const nlohmann::json& accessors = doc.contains("accessors") ? doc["accessors"] : none;
    const nlohmann::json& meshes = doc.contains("meshes") ? doc["meshes"] : none;
    const nlohmann::json& nodes = doc.contains("nodes") ? doc["nodes"] : none;
    if (!meshes.is_array() || !nodes.is_array()) return 0;
    std::vector<std::uint64_t> per_mesh(meshes.size());
    for (std::size_t m = 0; m < meshes.size(); ++m) per_mesh[m] = mesh_triangles(accessors, meshes[m]);
    std::uint64_t total = 0;
    for (const nlohmann::json& n : nodes) {
        if (!n.is_object() || !n.contains("mesh") || !n["mesh"].is_number_unsigned()) continue;
        const std::uint64_t m = n["mesh"].get<std::uint64_t>();
        if (m < per_mesh.size()) total += per_mesh[m];
        if (total > (std::uint64_t(1) << 62)) break;
    }
    return total;
}

} // namespace

UploadFacts check_upload(std::span<const unsigned char> bytes, const JsonLimits& json) {
    UploadFacts facts;
    facts.glb = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
    const std::span<const unsigned char> text = json_part(bytes, facts.glb);
    try {
        prescan_json(text, json, facts.glb ? "GLB JSON chunk" : "glTF");
    } catch (const JsonTooLarge& e) {
        throw pm::SceneError(e.what());
    }
    // Long strings (data: URIs, the bulk of a .gltf) are dropped as parsed:
    // the document kept is the small structure the count needs.
    const nlohmann::json::parser_callback_t drop_long_strings = [](int, nlohmann::json::parse_event_t event,
                                                                   nlohmann::json& value) {
        return !(event == nlohmann::json::parse_event_t::value && value.is_string() &&
                 value.get_ref<const std::string&>().size() > 256);
    };
    const nlohmann::json doc = nlohmann::json::parse(text.begin(), text.end(), drop_long_strings, false);
    if (doc.is_object()) facts.triangles = instanced_triangles(doc);
    return facts;
}

} // namespace pmd
