#pragma once
// Validation of glTF 2.0 input before the scene builder sees it.
//
// parse_gltf splits the GLB container and parses the JSON, once: the
// document it returns is what validation checks and what the builder reads
// (gltf_model.hpp), and photonmapd's precheck reads the same document
// through pm::GltfInput. prepare_gltf then checks the document, every
// reference between its objects and the accessor data against the rules of
// the glTF 2.0 specification whose violations the Khronos glTF-Validator
// reports as errors. Validator warnings and infos stay non-fatal.
//
// The result is the document with every buffer's bytes resolved beside it
// (so nothing later touches the file system), images handed over as encoded
// bytes (the loader decodes them) and primitives whose geometry has no data
// emptied with a warning. This file and its .cpp files do not use tinygltf.
#include "glb_container.hpp"
#include "gltf_validation_context.hpp"
#include <photonmap/json_scan.hpp>

#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace pm::detail {

struct GltfValidationOptions {
    std::string source;              // file or "<memory>", first word of every message
    std::filesystem::path base_dir;  // where relative URIs resolve
    bool allow_external_files = false;
    // Extensions the loader implements; any other extensionsRequired entry is refused.
    std::vector<std::string> supported_required_extensions;
};

// The container split and the JSON parsed; nothing validated yet.
struct ParsedGltf {
    std::string source;
    bool glb = false;
    gltf::GlbChunks chunks;  // spans into the caller's bytes
    gltf::Json document;     // an object
    gltf::Report report;     // warnings of the container
};

// Throws SceneError "<source>: <what>" for an empty or broken container, a
// JSON text past `limits` (scan_json, before it is parsed) or invalid JSON.
ParsedGltf parse_gltf(std::span<const unsigned char> bytes, const std::string& source, const JsonLimits& limits);

struct PreparedGltf {
    gltf::Json document;                             // rewritten for the builder
    std::vector<std::vector<unsigned char>> buffers; // bytes per buffers[i] (one zero byte when unavailable)
    std::vector<std::string> warnings;               // non-fatal findings
    std::vector<std::vector<unsigned char>> images;  // encoded bytes per images[i] (may be empty)
    std::vector<std::string> image_mime;             // per images[i]
};

// Throws SceneError "<source>: <json path>: <what>" (followed by up to a few
// further errors) when the input breaks a rule; where().element is the first
// error's JSON path. Reads files under base_dir only when allowed; never
// fetches remote URIs.
PreparedGltf prepare_gltf(ParsedGltf parsed, const GltfValidationOptions& options);

} // namespace pm::detail
