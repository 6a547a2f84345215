#pragma once
// glTF / GLB bytes to SceneData (before finalize). tinygltf is used by the files of
// src/gltf/ only (this loader and gltf_accessor); no header outside them names its types.
#include "../scene/scene_data.hpp"
#include <filesystem>
#include <memory>
#include <span>

namespace pm::detail {

std::unique_ptr<SceneData> load_gltf(std::span<const unsigned char> bytes, const LoadOptions& options,
                                     const std::filesystem::path& base_dir);

} // namespace pm::detail
