#pragma once
// Checks of an upload made before it is loaded: its media type, and what it
// would cost to load. The upload is read once (pm::GltfInput: the GLB
// container split, the JSON scanned against --max-json-depth and
// --max-json-values, then parsed); the same parsed input is what is loaded
// (pm::Scene::load), so its JSON is parsed once. Everything about the
// validity of the bytes (container, JSON, external uris) stays the
// library's: uploads load with LoadOptions::allow_external_files = false
// (scene_builder.hpp).
#include "service_limits.hpp"

#include <photonmap/gltf_input.hpp>

#include <span>
#include <string>

namespace pmd {

// Whether a Content-Type may carry a scene (GLB or glTF JSON). A missing type
// and application/octet-stream are accepted; the bytes decide. Parameters
// (";charset=...") are ignored.
bool is_scene_media_type(const std::string& content_type);

// Reads the upload with `options` (whose json limits are limits.json) and
// refuses, before any buffer is decoded: bytes that are neither a GLB (magic)
// nor JSON (first byte), naming what they look like (422 invalid_scene); JSON past the limits (422
// invalid_scene naming the flag), a GLB under a JSON media type (415), more
// triangles once every node's mesh is instanced than --max-triangles (422
// limit_exceeded: the loader's memory is about proportional to them, ~115
// bytes per triangle measured, so a small file instancing a mesh on
// thousands of nodes is refused before loading). Malformed input throws the
// library's pm::SceneError (422). `bytes` must outlive the input.
pm::GltfInput read_upload(std::span<const unsigned char> bytes, const std::string& content_type,
                          const pm::LoadOptions& options, const Limits& limits);

// Whether glTF JSON text names a buffer or image by a relative file name
// (no scheme such as data: or http:, not an absolute path): a file beside
// a multi-file .gltf, which photonmap-client would pack into the upload. For the message of a refused
// upload only: it parses the text again.
bool names_external_files(std::span<const unsigned char> json_text);

} // namespace pmd
