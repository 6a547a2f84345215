#pragma once
// Sampling the scene's lights: photon emission (first pass) and shadow-ray
// samples for direct illumination (second pass).
#include "scene_data.hpp"
#include "../sampling/rng.hpp"

#include <cstdint>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

namespace pm::detail {

// A photon leaving a light. Its power is the caller's share of the light's power.
struct EmittedRay {
    glm::vec3 origin;
    glm::vec3 dir;
    glm::vec3 power_scale{1.0f}; // area lights: the triangle's colour/power relative to the light's (textured
                                 // emitters); environment: by direction
};

// Point: the rejection sampler of docs/method.md over the sphere. Spot: uniform in the
// outer cone, accepted with the glTF falloff (so every photon carries equal
// power). Directional: uniform over a disk covering the scene's bounding
// sphere. Area: a triangle by power (AreaLightSampler), a uniform point in
// it, cosine direction about the front.
// Environment: a direction by the image's importance, then a point on the
// disk facing it that covers the bounding sphere, as for directional lights.
EmittedRay sample_emission(const SceneData& scene, std::size_t light, Rng& rng);

// One shadow-ray sample towards a light from point p: the interface every
// light kind implements (point, spot, directional, area; environment and
// textured emitters add their cases here).
//   delta light (pdf == 0): irradiance = E at p, radiance unused;
//   otherwise: radiance = L arriving along wi, pdf = solid-angle density of wi
//   at p, irradiance = radiance / pdf (the one-sample estimate of E, before the
//   cos at p).
// Estimators use `irradiance` alone; MIS weights use `pdf` against
// light_pdf() for directions the BSDF sampled.
struct DirectSample {
    glm::vec3 wi{0.0f};         // unit, from p towards the light
    float distance = 0.0f;      // to the light sample (infinity for directional / environment)
    glm::vec3 irradiance{0.0f}; // E at p from this sample if unoccluded, before the cos at p
    glm::vec3 radiance{0.0f};   // non-delta: L arriving along wi
    float pdf = 0.0f;           // non-delta: solid-angle density of wi; 0 = delta light
};

// u.xy picks the point on an area light (stratify it), u.z the triangle.
DirectSample sample_direct(const SceneData& scene, std::size_t light, const glm::vec3& p, glm::vec3 u);

// A BSDF-sampled ray from p reached light `light`: at `q` with the emitter's
// unit geometric normal `n` (finite lights), or escaped along wi (infinite
// lights; pass distance = infinity). Returns the solid-angle density with
// which sample_direct(light, p, .) would have produced wi; 0 for delta lights.
struct LightHit {
    glm::vec3 wi{0.0f};
    float distance = 0.0f;
    glm::vec3 n{0.0f};
    std::uint32_t triangle = 0; // of the emitter's mesh (area lights pick triangles by power)
};
float light_pdf(const SceneData& scene, std::size_t light, const glm::vec3& p, const LightHit& hit);

// Power heuristic (Veach) for n_a samples of density pdf_a against n_b of pdf_b.
inline float power_heuristic(float n_a, float pdf_a, float n_b, float pdf_b) {
    const float a = n_a * pdf_a, b = n_b * pdf_b;
    if (!(a > 0.0f)) return 0.0f;
    return (a * a) / (a * a + b * b);
}

// Radius of the disk that directional-light photons leave from: the scene's
// bounding sphere with a margin. The light's power is its irradiance times
// this disk's area, so that the photon density equals the irradiance.
float directional_disk_radius(const Bounds& bounds);

// Shadow ray from `origin` (p pushed off its surface) to the light sample: aimed
// at the sample itself, since measured from p the offset would carry the ray
// past a nearby area light's sample into its emitter.
bool light_visible(const SceneData& scene, const glm::vec3& p, const glm::vec3& origin, const DirectSample& sample);

// glTF spot falloff in [0, 1] for the cosine between the axis and a direction.
float spot_falloff(const Light& light, float cos_angle);

} // namespace pm::detail
