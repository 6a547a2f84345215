#include <photonmap/material.hpp>

#include <glm/common.hpp>

namespace pm {

namespace {
bool any_positive(const glm::vec3& v) { return v.x > 0.0f || v.y > 0.0f || v.z > 0.0f; }
} // namespace

bool Material::is_diffuse() const { return any_positive(diffuse); }
bool Material::is_specular() const { return any_positive(specular) || any_positive(transmission); }
bool Material::is_glossy() const { return any_positive(specular) && roughness >= kSmoothRoughness; }
bool Material::is_transmissive() const { return any_positive(transmission); }
bool Material::is_emissive() const { return any_positive(emission); }

} // namespace pm
