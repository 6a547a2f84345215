#pragma once
// Bounds-checked reading of glTF accessors (strided, normalised, sparse).
// Every failure is a SceneError naming the accessor and its user.
#include <glm/vec3.hpp>
#include <cstdint>
#include <string>
#include <vector>

namespace tinygltf { class Model; }

namespace pm::detail {

std::vector<glm::vec3> read_vec3_accessor(const tinygltf::Model& model, int accessor,
                                          const std::string& where);
std::vector<std::uint32_t> read_index_accessor(const tinygltf::Model& model, int accessor,
                                               const std::string& where);

} // namespace pm::detail
