#include <photonmap/material.hpp>

#include <glm/common.hpp>

namespace pm {

namespace {
bool any_positive(const glm::vec3& v) { return v.x > 0.0f || v.y > 0.0f || v.z > 0.0f; }
} // namespace

bool Material::is_diffuse() const { return any_positive(nominal.d); }
bool Material::is_specular() const { return any_positive(nominal.s) || any_positive(nominal.t); }
bool Material::is_glossy() const { return any_positive(nominal.s) && roughness >= kSmoothRoughness; }
bool Material::is_transmissive() const { return any_positive(nominal.t); }
bool Material::is_emissive() const { return any_positive(emission); }

} // namespace pm
