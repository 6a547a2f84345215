#pragma once
// Direct light from the environment at a diffuse surface (part of I1): one
// importance sample of the environment and one cosine sample of the
// Lambertian lobe per round, combined by multiple importance sampling (power
// heuristic), so that a sky (best found by the cosine) and a small bright
// sun (best found by the environment's sampler) are both cheap. A constant
// environment uses the cosine sample alone.
#include "../sampling/rng.hpp"
#include "../scene/scene_data.hpp"
#include "../shading/surface.hpp"

#include <glm/vec3.hpp>

namespace pm::detail {

// Irradiance E at s from lights[light] (the environment), unoccluded part,
// averaged over `rounds` stratified rounds.
glm::vec3 environment_irradiance(const SceneData& scene, std::size_t light, const Surface& s, int rounds, Rng& rng);

// Power-heuristic weight of a sample of density `pdf` against one of density `other`.
inline float power_heuristic(float pdf, float other) {
    const float a = pdf * pdf, b = other * other;
    return a + b > 0.0f ? a / (a + b) : 0.0f;
}

} // namespace pm::detail
