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
// A float or normalised-integer attribute (TEXCOORD_n, COLOR_0, TANGENT):
// `components` receives its element width (2, 3 or 4); non-finite values
// are an error.
std::vector<float> read_attribute_accessor(const tinygltf::Model& model, int accessor, int& components,
                                           const std::string& where);
std::vector<std::uint32_t> read_index_accessor(const tinygltf::Model& model, int accessor,
                                               const std::string& where);

} // namespace pm::detail
