#pragma once
// The GLB container (glTF 2.0 binary): 12-byte header, a JSON chunk and an
// optional BIN chunk.
#include "gltf_validation_context.hpp"

#include <span>

namespace pm::detail::gltf {

bool looks_like_glb(std::span<const unsigned char> bytes);

struct GlbChunks {
    bool has_json = false;
    std::span<const unsigned char> json;
    bool has_bin = false;
    std::span<const unsigned char> bin;
};

// Checks the header and chunk structure; problems are reported at
// "GLB byte <offset>". The spans point into `bytes`.
GlbChunks read_glb(std::span<const unsigned char> bytes, Report& report);

} // namespace pm::detail::gltf
