#pragma once
#include <glm/vec3.hpp>
#include <cstdint>
#include <string>

namespace pm {

enum class LightType { point, spot, directional, area, environment };

// A light in world space. Radiometric quantities per linear-sRGB channel.
struct Light {
    LightType type = LightType::point;
    std::string name;
    glm::vec3 position{0.0f};  // point, spot
    glm::vec3 direction{0.0f, 0.0f, -1.0f}; // spot and directional: where light travels
    // point/spot: intensity W/sr; directional: irradiance W/m^2; area: radiance W/(sr m^2);
    // environment: its constant radiance or the factor on its image
    glm::vec3 intensity{0.0f};
    float cos_inner = 1.0f;    // spot cone (glTF smooth falloff between inner and outer)
    float cos_outer = 0.0f;
    std::uint32_t mesh = 0;    // area: index of the emissive mesh among the scene's triangle meshes (internal SceneData::meshes)
    float area = 0.0f;         // area: total emitting area m^2
    glm::vec3 power{0.0f};     // emitted flux W (directional, environment: through the scene's bounding disk)
};

std::string to_string(LightType t);

} // namespace pm
