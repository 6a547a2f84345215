#pragma once
// Which media contain a point: needed where a path starts without having
// crossed into its medium (a camera inside a glass volume, a light inside one,
// a gather record on a diffuse object inside glass).
#include "scene_data.hpp"
#include "../shading/medium_stack.hpp"

#include <glm/vec3.hpp>

namespace pm::detail {

// Walks a ray from p to infinity through every surface and pairs the
// crossings of medium-bounding meshes: a back-side hit not preceded along the
// walk by the same material's front-side hit means p is inside that material.
// Closed, consistently wound meshes are assumed (an open one may misplace p).
MediumStack media_at(const SceneData& scene, const glm::vec3& p);

// The media an emitter's photons start in: at the light's position (point,
// spot), outside everything (directional, environment: they come from beyond
// the bounding sphere), in front of the emitting mesh's first triangle (area:
// an emitter is taken to lie in one medium).
MediumStack light_media(const SceneData& scene, std::size_t light);

} // namespace pm::detail
