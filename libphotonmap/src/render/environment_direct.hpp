#pragma once
// Direct light from the environment at a diffuse surface (part of I1): one
// importance sample of the environment and one cosine sample of the
// Lambertian lobe per round, combined by multiple importance sampling (power
// heuristic), so that a sky (best found by the cosine) and a small bright
// sun (best found by the environment's sampler) are both cheap. A constant
// environment uses the cosine sample alone.
#include "../sampling/rng.hpp"
#include "../scene/scene_data.hpp"
#include "../shading/gltf_bsdf.hpp"
#include "../shading/surface.hpp"

#include <glm/vec3.hpp>

namespace pm::detail {

// Direct light at s from lights[light] (the environment), unoccluded part,
// averaged over `rounds` stratified rounds, from the same samples:
//   irradiance E, and
//   diffuse: the radiance the BSDF's diffuse lobe reflects, its own
//   evaluation f |cos| against each sample (with `bsdf` null, E / pi).
struct EnvironmentDirect {
    glm::vec3 irradiance{0.0f};
    glm::vec3 diffuse{0.0f};
};
EnvironmentDirect environment_direct(const SceneData& scene, std::size_t light, const Surface& s,
                                     const GltfBsdf* bsdf, int rounds, Rng& rng);

// Next-event estimation of the environment on a glossy lobe (part of the
// specular layer): `rounds` samples of the environment's own strategy (its
// importance sampler, or, for a constant one, the cosine lobe about the
// shading normal), each weighted against the lobe's `bsdf_count` samples by
// the power heuristic when `mis` is set. A rough lobe (roughness 1 reflects
// half its VNDF samples below the horizon) is sampled far better this way;
// a sharp one keeps its BSDF samples' weight. Unoccluded part, before media.
glm::vec3 environment_glossy(const SceneData& scene, std::size_t light, const Surface& s, const GltfBsdf& bsdf,
                             int rounds, float bsdf_count, bool mis, Rng& rng);

// Whether environment_glossy runs on a lobe of this roughness. Under a
// constant sky a sharp lobe's own samples are nearly noiseless (weight G2/G1
// close to 1), and adding the cosine strategy costs more than it saves: in
// GlossyEnvironmentMis the summed variance of MIS against BSDF sampling alone
// was 0.45 / 0.039 at roughness 0.3, 0.51 / 0.26 at 0.5, 0.20 / 0.59 at 0.7
// and 0.031 / 0.56 at 1. An image has bright patches the lobe's samples
// miss, so there it always runs.
constexpr float kConstantSkyNeeRoughness = 0.6f;
inline bool environment_glossy_wanted(const EnvironmentMap& env, float roughness) {
    return !env.is_constant() || roughness >= kConstantSkyNeeRoughness;
}

// Solid-angle density with which environment_glossy picks wi at a vertex of
// shading normal ns (facing the viewer): what a BSDF-sampled ray that escapes
// weighs itself against.
float environment_light_pdf(const SceneData& scene, const glm::vec3& wi, const glm::vec3& ns);

// Power-heuristic weight of a sample of density `pdf` against one of density `other`.
inline float power_heuristic(float pdf, float other) {
    const float a = pdf * pdf, b = other * other;
    return a + b > 0.0f ? a / (a + b) : 0.0f;
}

} // namespace pm::detail
