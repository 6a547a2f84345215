#pragma once
#include <glm/vec3.hpp>
#include <string>

namespace pm {

// The method's material: per channel, diffuse d + specular s + transmission t <= 1.
// The loader maps glTF PBR onto it (see README "glTF mapping").
struct Material {
    std::string name;
    glm::vec3 diffuse{0.0f};      // Lambertian albedo d
    glm::vec3 specular{0.0f};     // reflectance s of the mirror / glossy lobe
    glm::vec3 transmission{0.0f}; // dielectric weight t; split by exact Fresnel at each hit
    float roughness = 0.0f;       // GGX alpha = roughness^2 for the specular lobe
    float ior = 1.5f;             // interior index of refraction; exterior is 1.0
    bool thin_walled = true;      // no volume: light passes without bending
    glm::vec3 sigma_a{0.0f};      // Beer-Lambert absorption inside solids, per metre
    glm::vec3 emission{0.0f};     // emitted radiance W/(sr m^2)
    bool double_sided = false;

    bool is_diffuse() const;      // any d > 0
    bool is_specular() const;     // any s > 0 or t > 0 (mirror, glossy or dielectric)
    bool is_glossy() const;       // s > 0 with a rough lobe
    bool is_transmissive() const; // any t > 0
    bool is_emissive() const;
};

// Below this roughness a specular lobe is treated as a perfect mirror.
inline constexpr float kSmoothRoughness = 0.02f;

} // namespace pm
