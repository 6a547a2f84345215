#include "gltf_precheck.hpp"

#include <photonmap/error.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstring>

namespace pmd {

namespace {

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return s;
}

std::uint32_t read_u32(const unsigned char* p) {
    return std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 | std::uint32_t(p[3]) << 24;
}

// The JSON text of a GLB (its first chunk) or of a .gltf upload.
std::span<const unsigned char> json_part(std::span<const unsigned char> bytes) {
    if (bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0) {
        if (bytes.size() < 20) throw pm::SceneError("GLB: truncated header (" + std::to_string(bytes.size()) + " bytes)");
        const std::uint32_t length = read_u32(bytes.data() + 8);
        if (length > bytes.size())
            throw pm::SceneError("GLB: header says " + std::to_string(length) + " bytes, got " +
                                 std::to_string(bytes.size()) + " (truncated)");
        const std::uint32_t chunk = read_u32(bytes.data() + 12);
        if (std::memcmp(bytes.data() + 16, "JSON", 4) != 0) throw pm::SceneError("GLB: first chunk is not JSON");
        if (std::uint64_t(chunk) + 20 > length) throw pm::SceneError("GLB: JSON chunk runs past the end (truncated)");
        return bytes.subspan(20, chunk);
    }
    return bytes;
}

void check_uris(const nlohmann::json& doc, const char* array) {
    const auto it = doc.find(array);
    if (it == doc.end() || !it->is_array()) return;
    for (std::size_t i = 0; i < it->size(); ++i) {
        const nlohmann::json& item = (*it)[i];
        if (!item.is_object()) continue;
        const auto uri = item.find("uri");
        if (uri == item.end()) continue;
        const std::string where = std::string(array) + "[" + std::to_string(i) + "].uri";
        if (!uri->is_string()) throw pm::SceneError(where + ": must be a string");
        const std::string& text = uri->get_ref<const std::string&>();
        if (lower(text.substr(0, 5)) != "data:") {
            const std::string shown = text.size() > 80 ? text.substr(0, 80) + "..." : text;
            throw pm::SceneError(where + ": external uri '" + shown +
                                 "' refused: the service accepts only self-contained input "
                                 "(GLB, or glTF with data: URIs)");
        }
    }
}

} // namespace

bool is_scene_media_type(const std::string& content_type) {
    std::string t = lower(content_type.substr(0, content_type.find(';')));
    t.erase(std::remove_if(t.begin(), t.end(), [](unsigned char c) { return std::isspace(c); }), t.end());
    return t.empty() || t == "model/gltf-binary" || t == "model/gltf+json" || t == "application/json" ||
           t == "application/octet-stream";
}

void check_self_contained(std::span<const unsigned char> bytes) {
    if (bytes.empty()) throw pm::SceneError("empty body");
    const std::span<const unsigned char> text = json_part(bytes);
    nlohmann::json doc;
    try {
        doc = nlohmann::json::parse(text.begin(), text.end());
    } catch (const nlohmann::json::exception& e) {
        throw pm::SceneError(std::string("invalid JSON: ") + e.what());
    }
    if (!doc.is_object()) throw pm::SceneError("invalid glTF: the top level is not a JSON object");
    check_uris(doc, "buffers");
    check_uris(doc, "images");
}

} // namespace pmd
