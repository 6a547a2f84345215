#pragma once
// What a ray hit: position, normals and material, with the geometric normal
// kept apart from the interpolated shading normal. The scene layer fills it
// (scene/make_surface.hpp); the BSDFs read it.
#include "shading_params.hpp"
#include <photonmap/material.hpp>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

namespace pm::detail {

struct Surface {
    glm::vec3 p;
    glm::vec3 ng;          // unit geometric normal of the front (CCW) side
    glm::vec3 ns;          // unit shading normal, on the same side as ng
    bool front = true;     // the ray arrived on the front side
    const Material* material = nullptr;
    ShadingParams params;  // the glTF values resolved at this hit: read these, not material's factors
    // Normals facing the side the ray came from.
    glm::vec3 ng_facing() const { return front ? ng : -ng; }
    glm::vec3 ns_facing() const { return front ? ns : -ns; }
};

} // namespace pm::detail
