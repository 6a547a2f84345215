#pragma once
// Checks of an upload made before the library sees it: its media type, and
// that it is self-contained. A buffer or image uri that is not a data: URI is
// refused here, so the loader is never even asked to open a file or URL.
#include <optional>
#include <span>
#include <string>

namespace pmd {

// Whether a Content-Type may carry a scene (GLB or glTF JSON). A missing type
// and application/octet-stream are accepted; the bytes decide. Parameters
// (";charset=...") are ignored.
bool is_scene_media_type(const std::string& content_type);

// Throws pm::SceneError (-> 422) when the bytes are not a GLB/glTF whose JSON
// parses, or when any buffers[i].uri / images[i].uri is not a data: URI.
void check_self_contained(std::span<const unsigned char> bytes);

} // namespace pmd
