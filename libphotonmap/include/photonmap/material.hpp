#pragma once
#include <glm/vec3.hpp>
#include <string>

namespace pm {

// A glTF 2.0 material as its factors (metallicRoughness with
// KHR_materials_specular, _ior, _transmission, _volume, _emissive_strength).
// Shading evaluates the glTF BRDF from these per hit (textures, when present,
// multiply them there); `nominal` is a derived summary for information and
// the effects analysis only.
struct Material {
    std::string name;
    glm::vec3 base_color{1.0f};      // baseColorFactor (linear)
    float metallic = 1.0f;           // metallicFactor
    float roughness = 1.0f;          // roughnessFactor; GGX alpha = roughness^2
    float ior = 1.5f;                // KHR_materials_ior; exterior is 1.0
    float specular_factor = 1.0f;    // KHR_materials_specular: weight of the dielectric specular layer
    glm::vec3 specular_color{1.0f};  // KHR_materials_specular: scales the dielectric F0
    float transmission = 0.0f;       // KHR_materials_transmission factor
    bool thin_walled = true;         // no volume: light passes without bending
    glm::vec3 sigma_a{0.0f};         // Beer-Lambert absorption inside solids, per metre (from attenuation)
    glm::vec3 emission{0.0f};        // emitted radiance W/(sr m^2) (emissiveFactor x strength)
    bool double_sided = false;
    // KHR_materials_unlit: seen in its base colour (x texture x vertex colour)
    // as emitted radiance, scattering nothing and lighting nothing (no light
    // source: no photons, no next-event estimation); nominal d = s = t = 0.
    bool unlit = false;

    // The method's d / s / t at normal incidence, derived from the factors:
    // per channel d + s + t <= 1. Not used for shading.
    struct Nominal {
        glm::vec3 d{0.0f}; // diffuse albedo
        glm::vec3 s{0.0f}; // specular reflectance (metal + dielectric layer)
        glm::vec3 t{0.0f}; // transmitted weight
    } nominal;

    bool is_diffuse() const;      // any nominal d > 0
    bool is_specular() const;     // any nominal s > 0 or t > 0 (mirror, glossy or dielectric)
    bool is_glossy() const;       // s > 0 with a rough lobe
    bool is_transmissive() const; // any nominal t > 0
    bool is_emissive() const;
};

// Below this roughness a specular lobe is treated as a perfect mirror.
inline constexpr float kSmoothRoughness = 0.02f;

} // namespace pm
