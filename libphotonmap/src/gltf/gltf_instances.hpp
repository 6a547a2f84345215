#pragma once
// EXT_mesh_gpu_instancing: the per-instance transforms a node's
// TRANSLATION / ROTATION / SCALE accessors give its mesh. Each instance is
// placed at node world x T x R x S (the extension's order); the builder
// copies the mesh once per instance, as it does for every node that uses it.
#include <glm/mat4x4.hpp>

#include <string>
#include <vector>

namespace tinygltf {
class Model;
class Value;
} // namespace tinygltf

namespace pm::detail {

// `extension` is the node's EXT_mesh_gpu_instancing object; `node_path` its
// JSON path ("nodes[3]"). Throws SceneError naming the attribute and its
// accessor for a missing or mistyped attribute, attributes whose counts
// differ, a zero-length rotation or a non-finite transform.
std::vector<glm::mat4> read_instance_transforms(const tinygltf::Model& model, const tinygltf::Value& extension,
                                                const std::string& node_path);

} // namespace pm::detail
