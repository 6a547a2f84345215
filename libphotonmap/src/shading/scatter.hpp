#pragma once
// The method's Russian roulette over diffuse d, specular s and transmission t,
// and the directions each event continues in. Shared by the photon tracer and
// by the camera paths of the renderer.
#include "fresnel.hpp"
#include "ggx.hpp"
#include "nominal_dst.hpp"
#include "surface.hpp"
#include "../sampling/rng.hpp"
#include "../sampling/warps.hpp"

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <algorithm>

namespace pm::detail {

// d, s, t at this hit: the dielectric weight is split by exact Fresnel.
struct Coefficients {
    glm::vec3 d{0.0f}, s{0.0f}, t{0.0f};
};

inline float max_component(const glm::vec3& v) { return std::max(v.x, std::max(v.y, v.z)); }

// Relative index n_t / n_i for a ray crossing the surface.
inline float relative_ior(const ShadingParams& p, const Surface& surf) {
    if (p.thin_walled) return p.ior;
    return surf.front ? p.ior : 1.0f / p.ior;
}

inline bool any_positive(const glm::vec3& v) { return v.x > 0.0f || v.y > 0.0f || v.z > 0.0f; }

inline Coefficients coefficients_at(const Surface& surf, const glm::vec3& dir) {
    const ShadingParams& p = surf.params;
    const Material::Nominal n = nominal_dst(p);
    Coefficients c{n.d, n.s, glm::vec3(0.0f)};
    if (any_positive(n.t)) {
        const float cos_i = std::abs(glm::dot(dir, surf.ns));
        float f = fresnel_dielectric(cos_i, relative_ior(p, surf));
        // A thin wall reflects at both faces: R + T^2 R / (1 - R^2) = 2R / (1 + R).
        if (p.thin_walled) f = 2.0f * f / (1.0f + f);
        c.s += n.t * f;
        c.t = n.t * (1.0f - f);
    }
    return c;
}

enum class Event { diffuse, specular, transmit, absorb };

struct EventChoice {
    Event event = Event::absorb;
    glm::vec3 weight{0.0f}; // multiply the carried power or throughput by this
};

// Colour-aware Russian roulette (Jensen): each event's probability is the
// max channel of coefficient x power over the max channel of power; carried
// power is rescaled by coefficient / probability, so its expectation is exact.
inline EventChoice choose_event(const Coefficients& c, const glm::vec3& power, float xi) {
    const float pmax = max_component(power);
    if (!(pmax > 0.0f)) return {};
    float pd = max_component(c.d * power) / pmax;
    float ps = max_component(c.s * power) / pmax;
    float pt = max_component(c.t * power) / pmax;
    const float sum = pd + ps + pt;
    if (sum > 1.0f) { // channels that peak in different events: keep the probabilities a distribution
        pd /= sum;
        ps /= sum;
        pt /= sum;
    }
    if (xi < pd) return {Event::diffuse, c.d / pd};
    if (xi < pd + ps) return {Event::specular, c.s / ps};
    if (xi < pd + ps + pt) return {Event::transmit, c.t / pt};
    return {};
}

// Cosine-distributed direction on the side the ray came from.
inline glm::vec3 sample_diffuse(const Surface& surf, glm::vec2 u) {
    const Frame3 frame(surf.ns_facing());
    glm::vec3 d = frame.to_world(square_to_cosine_hemisphere(u));
    // Keep it above the geometric surface, where the shading normal tilts away.
    if (glm::dot(d, surf.ng_facing()) <= 0.0f) d = reflect(d, surf.ng_facing());
    return glm::normalize(d);
}

// Mirror reflection, or a GGX lobe sample for rough surfaces. Returns the
// lobe weight in [0, 1] (0: the sample left through the surface).
inline float sample_specular(const Surface& surf, const glm::vec3& dir, glm::vec2 u, glm::vec3& out) {
    const ShadingParams& p = surf.params;
    const glm::vec3 n = surf.ns_facing();
    if (p.roughness < kSmoothRoughness || p.transmission > 0.0f) {
        out = glm::normalize(reflect(dir, n));
        if (glm::dot(out, surf.ng_facing()) <= 0.0f) out = glm::normalize(reflect(dir, surf.ng_facing()));
        return 1.0f;
    }
    const Frame3 frame(n);
    const glm::vec3 wo = frame.to_local(-dir);
    if (wo.z <= 0.0f) {
        out = glm::normalize(reflect(dir, surf.ng_facing()));
        return 1.0f;
    }
    glm::vec3 wi;
    const float w = ggx_sample_reflection(wo, p.roughness * p.roughness, u, wi);
    out = glm::normalize(frame.to_world(wi));
    if (glm::dot(out, surf.ng_facing()) <= 0.0f) return 0.0f;
    return w;
}

// Refraction for solids; thin walls let light through unbent. False on TIR
// (coefficients_at already gave TIR all of the weight to reflection).
inline bool sample_transmission(const Surface& surf, const glm::vec3& dir, glm::vec3& out) {
    if (surf.params.thin_walled) {
        out = dir;
        return true;
    }
    return refract(dir, surf.ns_facing(), relative_ior(surf.params, surf), out);
}

// Beer-Lambert attenuation over a segment of length t that ended at `surf`:
// the segment ran inside a solid when it hit that solid from the back.
inline glm::vec3 medium_transmittance(const Surface& surf, float t) {
    const ShadingParams& p = surf.params;
    if (surf.front || p.thin_walled || !(p.transmission > 0.0f && p.metallic < 1.0f)) return glm::vec3(1.0f);
    return glm::exp(-p.sigma_a * t);
}

} // namespace pm::detail
