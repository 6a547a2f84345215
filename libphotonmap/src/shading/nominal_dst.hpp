#pragma once
// The method's d / s / t at normal incidence from glTF parameters: metal
// reflects baseColor; the dielectric layer reflects F0 = ((ior-1)/(ior+1))^2
// x specularColor x specularFactor and passes the rest to the diffuse or
// transmissive base. A summary (Material::nominal), not the BRDF.
#include "shading_params.hpp"

#include <photonmap/material.hpp>

#include <glm/common.hpp>

namespace pm::detail {

inline Material::Nominal nominal_dst(const ShadingParams& p) {
    const float r = (p.ior - 1.0f) / (p.ior + 1.0f);
    const glm::vec3 f0 = glm::min(glm::vec3(r * r) * p.specular_color, glm::vec3(1.0f)) * p.specular_factor;
    const float dielectric = 1.0f - p.metallic;
    const float opaque = dielectric * (1.0f - p.transmission);
    Material::Nominal n;
    n.s = p.metallic * p.base_color + opaque * f0;
    n.d = opaque * (1.0f - f0) * p.base_color;
    n.t = dielectric * p.transmission * p.base_color;
    // Guard d + s + t <= 1 per channel against rounding.
    for (int c = 0; c < 3; ++c) {
        const float sum = n.d[c] + n.s[c] + n.t[c];
        if (sum > 1.0f) {
            n.d[c] /= sum;
            n.s[c] /= sum;
            n.t[c] /= sum;
        }
    }
    return n;
}

} // namespace pm::detail
