#pragma once
// The environment light a glTF carries for itself (docs/environment.md):
// the scene's extras entry
//   "extras": {"photonmap_environment": {"bufferView": N, "radiance": [r, g, b]}}
// where bufferView N holds a Radiance .hdr or OpenEXR equirectangular image
// (its bytes as in the file) and radiance multiplies it; without bufferView,
// radiance is a constant environment. Extras keep the file valid glTF for
// every other tool, which simply ignores it.
#include <photonmap/environment.hpp>

#include <optional>

namespace tinygltf { class Model; }

namespace pm::detail {

// scene: index into model.scenes (-1: none). Throws SceneError naming the member.
std::optional<Environment> read_gltf_environment(const tinygltf::Model& model, int scene);

} // namespace pm::detail
