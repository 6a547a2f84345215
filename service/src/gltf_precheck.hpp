#pragma once
// Checks of an upload made before the library sees it: its media type, and
// what it would cost to parse and to load. Everything about the validity of
// the bytes (container, JSON, external uris) stays the library's:
// load_upload loads with LoadOptions::allow_external_files = false.
#include "json_prescan.hpp"

#include <cstdint>
#include <span>
#include <string>

namespace pmd {

// Whether a Content-Type may carry a scene (GLB or glTF JSON). A missing type
// and application/octet-stream are accepted; the bytes decide. Parameters
// (";charset=...") are ignored.
bool is_scene_media_type(const std::string& content_type);

struct UploadFacts {
    bool glb = false;
    // Triangles once every node's mesh is instanced, counted from the
    // accessors' counts without decoding any buffer: the loader's memory is
    // about proportional to it (~115 bytes per triangle measured), so a small
    // file instancing a mesh on thousands of nodes is refused before loading.
    std::uint64_t triangles = 0;
};

// Scans the JSON (of a .gltf, or a GLB's JSON chunk) against `json` (depth
// and value count, before anything is parsed), then parses it without its
// long strings (data: URIs) to count triangles. Throws pm::SceneError for a
// limit crossed; malformed input is left to the library (facts stay zero).
UploadFacts check_upload(std::span<const unsigned char> bytes, const JsonLimits& json);

} // namespace pmd
