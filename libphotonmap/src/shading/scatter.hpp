#pragma once
// The method's Russian roulette over the d, s and t lobes of the glTF BSDF
// (their directional albedos at the hit). One roulette for the photon tracer
// and for the camera paths, so maps and gather make the same choices.
#include "gltf_bsdf.hpp"
#include "surface.hpp"

#include <glm/common.hpp>
#include <glm/exponential.hpp>
#include <algorithm>

namespace pm::detail {

using Coefficients = LobeAlbedo;

inline float max_component(const glm::vec3& v) { return std::max(v.x, std::max(v.y, v.z)); }
inline bool any_positive(const glm::vec3& v) { return v.x > 0.0f || v.y > 0.0f || v.z > 0.0f; }

enum class Event { diffuse, specular, transmit, absorb };

struct EventChoice {
    Event event = Event::absorb;
    glm::vec3 weight{0.0f};   // coefficient / probability
    float probability = 0.0f; // of the chosen event
};

// Colour-aware Russian roulette (Jensen): each event's probability is the
// max channel of coefficient x power over the max channel of power; with
// `absorb` false the probabilities are renormalised to sum to one (camera
// paths, where absorbing a sample only adds variance). The carried power or
// throughput is rescaled by 1 / probability, so its expectation is exact.
inline EventChoice choose_event(const Coefficients& c, const glm::vec3& power, float xi, bool absorb = true) {
    const float pmax = max_component(power);
    if (!(pmax > 0.0f)) return {};
    float pd = max_component(c.d * power) / pmax;
    float ps = max_component(c.s * power) / pmax;
    float pt = max_component(c.t * power) / pmax;
    const float sum = pd + ps + pt;
    if (!(sum > 0.0f)) return {};
    if (sum > 1.0f || !absorb) { // channels that peak in different events: keep the probabilities a distribution
        pd /= sum;
        ps /= sum;
        pt /= sum;
    }
    if (xi < pd) return {Event::diffuse, c.d / pd, pd};
    if (xi < pd + ps) return {Event::specular, c.s / ps, ps};
    if (xi < pd + ps + pt && pt > 0.0f) return {Event::transmit, c.t / pt, pt};
    return {};
}

// The chosen lobe's sample; `ok` false ends the path.
inline BsdfSample sample_event(const GltfBsdf& bsdf, Event e, glm::vec2 u, float u_lobe) {
    switch (e) {
    case Event::diffuse: return bsdf.sample_diffuse(u);
    case Event::specular: return bsdf.sample_specular(u, u_lobe);
    case Event::transmit: return bsdf.sample_transmission();
    case Event::absorb: break;
    }
    return {};
}

} // namespace pm::detail
