#pragma once
// The glTF 2.0 BSDF at one hit (spec Appendix B with KHR_materials_specular,
// _ior and _transmission):
//   metal      = conductor_fresnel(F0 = baseColor) x GGX specular
//   dielectric = fresnel_mix(F0 = ((ior-1)/(ior+1))^2 x specularColor, weight = specularFactor,
//                            base = mix(diffuse(baseColor), specular_btdf(baseColor), transmission),
//                            layer = GGX specular)
//   material   = mix(dielectric, metal, metallic)
// with Schlick Fresnel on VdotH, GGX alpha = roughness^2 and height-correlated
// Smith G2. fresnel_mix scales the base by (1 - weight max(F)), the btdf too.
// Transmission is smooth; so is a transmissive material's reflection.
//
// One deliberate deviation: the spec evaluates the base's (1 - w max F) at the
// diffuse pair's VdotH, which for a smooth or slightly rough layer makes
// d + s exceed 1 at grazing angles (up to +0.77 at mu -> 0), and a photon
// tracer cannot carry gained energy. Here F in that factor is the layer's
// directional albedo A(mu), applied reciprocally (Kelemen / Szirmay-Kalos):
//   f_d = kd baseColor / pi (1 - A(mu_o)) (1 - A(mu_i)) / (1 - A_avg),
// whose albedo is exactly kd baseColor (1 - A(mu_o)): d + s + t <= 1 everywhere.
// With specularFactor 0 it is plain Lambert.
//
// Three lobes: d (diffuse base), s (metal + specular layer: glossy, or a
// mirror below kSmoothRoughness) and t (refraction or thin-wall pass). Their
// directional albedos at wo drive one roulette for the photon tracer and the
// camera paths alike.
#include "surface.hpp"
#include "../sampling/warps.hpp"

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

namespace pm::detail {

struct LobeAlbedo {
    glm::vec3 d{0.0f}, s{0.0f}, t{0.0f};
};

struct BsdfSample {
    glm::vec3 wi{0.0f};     // world, unit
    glm::vec3 weight{0.0f}; // f |cos| / pdf (delta lobes: the lobe's reflectance / transmittance)
    float pdf = 0.0f;       // solid angle; 0 for delta lobes
    bool ok = false;
};

struct BsdfOptions {
    bool multiple_scattering = false; // Kulla-Conty energy compensation of the GGX lobe
};

class GltfBsdf {
public:
    // dir: travel direction of the ray arriving at s (wo = -dir).
    GltfBsdf(const Surface& s, const glm::vec3& dir, const BsdfOptions& options = {});

    const LobeAlbedo& albedo() const { return m_albedo; }
    bool glossy() const { return m_glossy; }            // s is a rough (non-delta) lobe
    float roughness() const { return m_rough; }
    bool has_diffuse() const;
    bool has_specular() const;
    bool has_transmission() const;

    // f |cos_i| for the non-delta lobes; wi world, unit. 0 below the surface.
    glm::vec3 eval_diffuse(const glm::vec3& wi) const;
    // The diffuse lobe's incident-angle factor (1 - A(mu)) / (1 - A_avg) for
    // light arriving along the direction this BSDF was made with (wo = -dir
    // is then the incident direction): what a photon stored here carries on
    // top of its flux, so that albedo().d / pi times a density estimate is
    // the lobe's reflected radiance (1 for a plain Lambert base).
    float diffuse_arrival_factor() const { return m_base_o * m_base_norm; }
    glm::vec3 eval_glossy(const glm::vec3& wi) const;
    // Density of sample_specular on a glossy lobe (solid angle).
    float pdf_glossy(const glm::vec3& wi) const;

    BsdfSample sample_diffuse(glm::vec2 u) const;
    BsdfSample sample_specular(glm::vec2 u, float u_lobe = 0.5f) const;
    // The delta transmission; its weight is the lobe's transmittance, what
    // flux carries across. Radiance also changes by (n_i / n_t)^2 there: the
    // integrator's, from the media its path is in (render/integrator.cpp).
    BsdfSample sample_transmission() const;

private:
    float layer_albedo(float mu) const;  // A(mu): max-channel albedo of the weighted dielectric layer
    glm::vec3 fresnel(float cos_h) const; // metal + weighted dielectric layer, Schlick

    ShadingParams m_p;
    Frame3 m_frame;                // shading normal facing wo (geometric when that one faces away)
    glm::vec3 m_ng;                // geometric normal facing wo
    glm::vec3 m_wo_world, m_wo;    // world / local
    bool m_thin = true, m_front = true;
    float m_rough = 0.0f, m_alpha = 0.0f;
    bool m_glossy = false, m_ms = false;
    glm::vec3 m_f0{0.0f};          // F0 of the combined specular (metal + w x dielectric)
    float m_f90 = 0.0f;
    float m_f0_max = 0.0f;         // max channel of the dielectric F0 (unweighted)
    float m_kd = 0.0f, m_kt = 0.0f;
    float m_base_o = 1.0f;         // 1 - A(mu_o)
    float m_base_norm = 0.0f;      // 1 / (1 - A_avg), 0 when the layer reflects everything
    float m_ms_o = 0.0f;           // Kulla-Conty: 1 - E(mu_o)
    glm::vec3 m_ms_scale{0.0f};    // Kulla-Conty: F_ms / (pi (1 - E_avg))
    float m_ms_share = 0.0f;       // probability of the multiple-scattering sub-lobe within s
    glm::vec3 m_mirror{0.0f};      // delta reflectance (smooth s)
    glm::vec3 m_trans{0.0f};       // delta transmittance
    LobeAlbedo m_albedo;
};

// Relative index n_t / n_i for a ray crossing the surface.
float relative_ior(const ShadingParams& p, const Surface& surf);

} // namespace pm::detail
