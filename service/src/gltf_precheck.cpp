#include "gltf_precheck.hpp"

#include "api_error.hpp"

#include <photonmap/json_scan.hpp>

#include <algorithm>
#include <cctype>
#include <optional>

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

} // namespace

bool is_scene_media_type(const std::string& content_type) {
    std::string t = lower(content_type.substr(0, content_type.find(';')));
    t.erase(std::remove_if(t.begin(), t.end(), [](unsigned char c) { return std::isspace(c); }), t.end());
    return t.empty() || t == "model/gltf-binary" || t == "model/gltf+json" || t == "application/json" ||
           t == "application/octet-stream";
}

pm::GltfInput read_upload(std::span<const unsigned char> bytes, const std::string& content_type,
                          const pm::LoadOptions& options, const Limits& limits) {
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
