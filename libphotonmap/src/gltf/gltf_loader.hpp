#pragma once
// glTF / GLB bytes to SceneData (before finalize). tinygltf is used by the files of
// src/gltf/ only (this loader, gltf_model and gltf_accessor); no header outside them names its types.
#include "../scene/scene_data.hpp"
#include "gltf_validation.hpp"
#include <filesystem>
#include <memory>
#include <span>

namespace pm::detail {

// Validates and builds an input parse_gltf read (its JSON is not parsed again).
std::unique_ptr<SceneData> load_gltf(ParsedGltf parsed, const LoadOptions& options,
                                     const std::filesystem::path& base_dir);
// parse_gltf with options.json, then the above.
std::unique_ptr<SceneData> load_gltf(std::span<const unsigned char> bytes, const LoadOptions& options,
                                     const std::filesystem::path& base_dir);

} // namespace pm::detail
