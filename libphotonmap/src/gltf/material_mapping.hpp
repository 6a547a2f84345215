#pragma once
// glTF metallicRoughness (+ transmission, ior, volume, specular, emissive
// strength) factors, validated and clamped, into pm::Material (with its
// nominal d / s / t). Plain values in, so that the mapping is testable
// without a glTF file.
#include <photonmap/material.hpp>
#include <glm/vec3.hpp>
#include <limits>
#include <string>
#include <vector>

namespace pm::detail {

struct GltfMaterialInput {
    std::string name;
    glm::vec3 base_color{1.0f};
    float metallic = 1.0f;
    float roughness = 1.0f;
    float transmission = 0.0f;
    float ior = 1.5f;
    bool has_volume = false;
    float thickness = 0.0f;
    glm::vec3 attenuation_color{1.0f};
    float attenuation_distance = std::numeric_limits<float>::infinity();
    float specular_factor = 1.0f;
    glm::vec3 specular_color{1.0f};
    glm::vec3 emissive{0.0f};
    float emissive_strength = 1.0f;
    bool double_sided = false;
    bool unlit = false; // KHR_materials_unlit present
};

// Out-of-range inputs are clamped with a message in `warnings` naming `where`.
Material map_gltf_material(const GltfMaterialInput& in, const std::string& where,
                           std::vector<std::string>& warnings);

} // namespace pm::detail
