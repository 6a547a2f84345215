#include "gltf_precheck.hpp"

#include "api_error.hpp"

#include <nlohmann/json.hpp>
#include <photonmap/json_scan.hpp>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <optional>
#include <string_view>

namespace pmd {

namespace {

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return s;
}

bool is_json_type(const std::string& content_type) {
    const std::string t = content_type.substr(0, content_type.find(';'));
    return t.find("json") != std::string::npos;
}

// What well-known bytes at the start of a body are, for the message refusing
// it; "" when unrecognised.
std::string looks_like(std::span<const unsigned char> b) {
    const auto starts = [&](std::string_view sig) {
        return b.size() >= sig.size() && std::equal(sig.begin(), sig.end(), b.begin(),
                                                    [](char s, unsigned char c) { return (unsigned char)s == c; });
    };
    if (starts("\xFF\xD8\xFF")) return "a JPEG image";
    if (starts("\x89PNG")) return "a PNG image";
    if (starts("GIF8")) return "a GIF image";
    if (starts("RIFF") && b.size() >= 12 && std::string_view(reinterpret_cast<const char*>(b.data()) + 8, 4) == "WEBP")
        return "a WebP image";
    if (starts("\x76\x2F\x31\x01")) return "an OpenEXR image";
    if (starts("#?RADIANCE") || starts("#?RGBE")) return "a Radiance HDR image";
    if (starts("\x1F\x8B")) return "gzip data (send it with Content-Encoding: gzip)";
    if (starts("PK\x03\x04")) return "a ZIP archive (send the .glb or .gltf inside it)";
    if (starts("%PDF")) return "a PDF document";
    if (starts("<")) return "HTML or XML";
    return "";
}

// The byte a JSON text can start with (after whitespace). A UTF-8 byte order
// mark is left to the library, which names it.
bool may_start_json(unsigned char c) {
    return c == '{' || c == '[' || c == '"' || c == '-' || (c >= '0' && c <= '9') || c == 't' || c == 'f' ||
           c == 'n' || c == 0xEF;
}

// Refuses a body that is neither a GLB (by its magic) nor JSON (by its first
// byte), naming what it looks like. Without it the library's JSON scan would
// report whatever it met first in the bytes of, say, a JPEG (a nesting limit).
void check_container(std::span<const unsigned char> bytes) {
    const auto first = std::find_if(bytes.begin(), bytes.end(), [](unsigned char c) { return !std::isspace(c); });
    if (first == bytes.end()) return; // empty: the library says so
    if (bytes.size() >= 4 && std::equal(bytes.begin(), bytes.begin() + 4, "glTF")) return;
    if (may_start_json(*first)) return;
    const auto hex = [](unsigned char c) {
        char buf[4];
        std::snprintf(buf, sizeof buf, "%02X", unsigned(c));
        return std::string(buf);
    };
    std::string head;
    for (std::size_t i = 0; i < std::min<std::size_t>(4, bytes.size()); ++i) {
        if (i > 0) head += ' ';
        head += hex(bytes[i]);
    }
    const std::string first_byte = "0x" + hex(*first);
    const std::string what = looks_like(bytes);
    throw ApiError(422, "invalid_scene",
                   "the body is neither a GLB (its first bytes " + head +
                       " are not the magic \"glTF\") nor glTF JSON (it starts with byte " + first_byte +
                       ", not '{')" + (what.empty() ? "" : "; it looks like " + what));
}

} // namespace

bool is_scene_media_type(const std::string& content_type) {
    std::string t = lower(content_type.substr(0, content_type.find(';')));
    t.erase(std::remove_if(t.begin(), t.end(), [](unsigned char c) { return std::isspace(c); }), t.end());
    return t.empty() || t == "model/gltf-binary" || t == "model/gltf+json" || t == "application/json" ||
           t == "application/octet-stream";
}

bool names_external_files(std::span<const unsigned char> json_text) {
    const nlohmann::json doc = nlohmann::json::parse(json_text.begin(), json_text.end(), nullptr, false);
    if (!doc.is_object()) return false;
    for (const char* key : {"buffers", "images"}) {
        const auto list = doc.find(key);
        if (list == doc.end() || !list->is_array()) continue;
        for (const nlohmann::json& item : *list) {
            if (!item.is_object()) continue;
            const auto uri = item.find("uri");
            if (uri == item.end() || !uri->is_string()) continue;
            // A relative file name: no scheme (data:, http:, file:), not an absolute path.
            const std::string& u = uri->get_ref<const std::string&>();
            const std::size_t colon = u.find(':');
            if (!u.empty() && u[0] != '/' && (colon == std::string::npos || colon > u.find('/'))) return true;
        }
    }
    return false;
}

pm::GltfInput read_upload(std::span<const unsigned char> bytes, const std::string& content_type,
                          const pm::LoadOptions& options, const Limits& limits) {
    check_container(bytes);
    std::optional<pm::GltfInput> input;
    try {
        input.emplace(pm::GltfInput::read(bytes, options));
    } catch (const pm::JsonLimitError& e) {
        throw ApiError(422, "invalid_scene", std::string(e.what()) + " (" + json_limit_flag(e.crossed()) + ")");
    }
    if (input->is_glb() && is_json_type(content_type))
        throw ApiError(415, "unsupported_media_type",
                       "the body is a GLB (binary glTF) but Content-Type is '" + content_type +
                           "': send it as model/gltf-binary");
    if (const std::uint64_t triangles = input->instanced_triangles(); triangles > limits.max_triangles)
        throw ApiError(422, "limit_exceeded",
                       "the scene has " + std::to_string(triangles) +
                           " triangles once its meshes are instanced on their nodes; the limit is " +
                           std::to_string(limits.max_triangles) + " (--max-triangles)");
    return std::move(*input);
}

} // namespace pmd
