#pragma once
// Triangles of a glTF document once every node's mesh is instanced, from the
// accessors' counts alone (no buffer decoded). The document is not validated
// yet: anything malformed counts as nothing.
#include <nlohmann/json_fwd.hpp>

#include <cstdint>

namespace pm::detail {

std::uint64_t instanced_triangles(const nlohmann::json& doc);

// Copies of its mesh a node makes: 1, or with EXT_mesh_gpu_instancing the
// largest count among its attributes' accessors (an upper bound when they
// disagree, which the builder refuses).
std::uint64_t mesh_instances(const nlohmann::json& doc, const nlohmann::json& node);

} // namespace pm::detail
