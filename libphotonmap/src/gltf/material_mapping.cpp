#include "material_mapping.hpp"

#include "../shading/nominal_dst.hpp"

#include <glm/common.hpp>
#include <glm/exponential.hpp>
#include <glm/vector_relational.hpp>
#include <algorithm>
#include <cmath>

namespace pm::detail {

namespace {

float clamp_warn(float v, float lo, float hi, const std::string& what, std::vector<std::string>& w) {
    if (!std::isfinite(v)) {
        w.push_back(what + " is not finite; using " + std::to_string(lo));
        return lo;
    }
    if (v < lo || v > hi) {
        w.push_back(what + " = " + std::to_string(v) + " clamped to [" + std::to_string(lo) + ", " +
                    std::to_string(hi) + "]");
        return std::clamp(v, lo, hi);
    }
    return v;
}

glm::vec3 clamp_warn(glm::vec3 v, float lo, float hi, const std::string& what, std::vector<std::string>& w) {
    bool reported = false;
    for (int i = 0; i < 3; ++i) {
        if (!std::isfinite(v[i]) || v[i] < lo || v[i] > hi) {
            if (!reported) w.push_back(what + " outside [" + std::to_string(lo) + ", " + std::to_string(hi) +
                                       "]; clamped");
            reported = true;
            v[i] = std::isfinite(v[i]) ? std::clamp(v[i], lo, hi) : lo;
        }
    }
    return v;
}

} // namespace

Material map_gltf_material(const GltfMaterialInput& in, const std::string& where,
                           std::vector<std::string>& warnings) {
    const glm::vec3 color = clamp_warn(in.base_color, 0.0f, 1.0f, where + ": baseColorFactor", warnings);
    const float metallic = clamp_warn(in.metallic, 0.0f, 1.0f, where + ": metallicFactor", warnings);
    const float roughness = clamp_warn(in.roughness, 0.0f, 1.0f, where + ": roughnessFactor", warnings);
    const float transmission = clamp_warn(in.transmission, 0.0f, 1.0f, where + ": transmissionFactor", warnings);
    const float ior = clamp_warn(in.ior, 1.0f, 10.0f, where + ": ior", warnings);
    const float spec_factor = clamp_warn(in.specular_factor, 0.0f, 1.0f, where + ": specularFactor", warnings);
    const glm::vec3 spec_color =
        clamp_warn(in.specular_color, 0.0f, 1.0f, where + ": specularColorFactor", warnings);

    Material m;
    m.name = in.name;
    m.base_color = color;
    m.metallic = metallic;
    m.roughness = roughness;
    m.transmission = transmission;
    m.ior = ior;
    m.specular_factor = spec_factor;
    m.specular_color = spec_color;
    m.double_sided = in.double_sided;

    // thicknessFactor > 0 only says "this mesh is a solid": the ray tracer measures the real thickness
    // along every segment, so the factor's value (and thicknessTexture) are a rasteriser's stand-in, unused.
    m.thin_walled = !(in.has_volume && in.thickness > 0.0f);
    const bool absorbs = std::isfinite(in.attenuation_distance) && in.attenuation_distance > 0.0f &&
                         glm::any(glm::lessThan(in.attenuation_color, glm::vec3(1.0f)));
    if (absorbs && m.thin_walled && in.has_volume)
        warnings.push_back(where + ": attenuation ignored (thicknessFactor 0 makes the material thin-walled)");
    if (absorbs && !m.thin_walled) {
        // attenuationColor 0 would be an infinite coefficient: 1e-6 keeps it finite (exp(-13.8 d / D)),
        // and the cap keeps sigma * t finite-or-+inf, never NaN, for tiny attenuationDistance.
        const glm::vec3 ac = glm::clamp(in.attenuation_color, glm::vec3(1e-6f), glm::vec3(1.0f));
        m.sigma_a = glm::min(-glm::log(ac) / in.attenuation_distance, glm::vec3(1e30f));
    }
    const float strength = clamp_warn(in.emissive_strength, 0.0f, 1e9f, where + ": emissiveStrength", warnings);
    m.emission = clamp_warn(in.emissive, 0.0f, 1.0f, where + ": emissiveFactor", warnings) * strength;

    m.nominal = nominal_dst(params_from_factors(m));
    if (in.unlit) {
        // Only the base colour (and alpha) counts: it is shown, not lit (make_unlit).
        m.unlit = true;
        m.emission = glm::vec3(0.0f);
        m.nominal = {};
        if (in.emissive != glm::vec3(0.0f) || in.transmission > 0.0f)
            warnings.push_back(where + ": KHR_materials_unlit shows the base colour only; emission and transmission ignored");
        return m;
    }
    if (m.is_transmissive() && roughness >= kSmoothRoughness)
        warnings.push_back(where + ": rough transmission is rendered as smooth refraction");
    return m;
}

} // namespace pm::detail
