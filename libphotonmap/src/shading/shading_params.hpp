#pragma once
// The glTF material parameters resolved at one hit: the material's factors
// times whatever varies over the surface (textures, vertex colours). Every
// shading decision reads these, never the Material's factors directly, so
// textured and untextured surfaces go through the same BRDF.
#include <photonmap/material.hpp>

#include <glm/vec3.hpp>

namespace pm::detail {

struct ShadingParams {
    glm::vec3 base_color{1.0f};     // linear RGB
    float alpha = 1.0f;             // baseColor alpha (coverage)
    float metallic = 1.0f;
    float roughness = 1.0f;         // perceptual; GGX alpha = roughness^2
    float transmission = 0.0f;
    float specular_factor = 1.0f;
    glm::vec3 specular_color{1.0f};
    float ior = 1.5f;
    glm::vec3 emission{0.0f};       // W/(sr m^2)
    bool thin_walled = true;
    glm::vec3 sigma_a{0.0f};        // per metre, inside solids
    bool double_sided = false;
};

// KHR_materials_unlit (Material::unlit), applied after textures: the base
// colour becomes emitted radiance and every lobe goes black.
inline void make_unlit(ShadingParams& p) {
    p.emission = p.base_color;
    p.base_color = glm::vec3(0.0f);
    p.metallic = 0.0f;
    p.specular_factor = 0.0f;
    p.transmission = 0.0f;
}

// The material's factors alone (no textures).
inline ShadingParams params_from_factors(const Material& m) {
    ShadingParams p;
    p.base_color = m.base_color;
    p.metallic = m.metallic;
    p.roughness = m.roughness;
    p.transmission = m.transmission;
    p.specular_factor = m.specular_factor;
    p.specular_color = m.specular_color;
    p.ior = m.ior;
    p.emission = m.emission;
    p.thin_walled = m.thin_walled;
    p.sigma_a = m.sigma_a;
    p.double_sided = m.double_sided;
    return p;
}

} // namespace pm::detail
