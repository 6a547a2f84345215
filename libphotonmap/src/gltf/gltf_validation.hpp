#pragma once
// Validation of glTF 2.0 input before tinygltf sees it.
//
// Checks the GLB container, the JSON document, every reference between its
// objects and the accessor data against the rules of the glTF 2.0
// specification whose violations the Khronos glTF-Validator reports as
// errors. Validator warnings and infos stay non-fatal.
//
// The result is the document rewritten for the parser: every buffer names an
// in-memory resource (so tinygltf never touches the file system), images are
// handed over as encoded bytes (the loader decodes them, tinygltf does not)
// and primitives whose geometry has no data
// are emptied with a warning. This file and its .cpp files do not use
// tinygltf.
#include <filesystem>
#include <map>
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

struct PreparedGltf {
    std::string json;                                             // the document to parse
    std::map<std::string, std::vector<unsigned char>> resources;  // synthetic uri -> bytes
    std::vector<std::string> warnings;                            // non-fatal findings
    std::vector<std::vector<unsigned char>> images;               // encoded bytes per images[i] (may be empty)
    std::vector<std::string> image_mime;                          // per images[i]
};

// Throws SceneError "<source>: <json path>: <what>" (followed by up to a few
// further errors) when the input breaks a rule. Reads files under base_dir
// only when allowed; never fetches remote URIs.
PreparedGltf prepare_gltf(std::span<const unsigned char> bytes, const GltfValidationOptions& options);

} // namespace pm::detail
