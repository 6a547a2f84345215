#pragma once
// The one check of an upload made before the library sees it: its media type.
// Everything about the bytes (container, JSON, external uris) is the
// library's: load_upload loads with LoadOptions::allow_external_files = false,
// so the document is parsed once and one rule owns the uri policy.
#include <string>

namespace pmd {

// Whether a Content-Type may carry a scene (GLB or glTF JSON). A missing type
// and application/octet-stream are accepted; the bytes decide. Parameters
// (";charset=...") are ignored.
bool is_scene_media_type(const std::string& content_type);

} // namespace pmd
