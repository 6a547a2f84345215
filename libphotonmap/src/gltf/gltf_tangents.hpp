#pragma once
// Tangents for normal mapping when a primitive has no TANGENT attribute,
// following Mikkelsen's MikkTSpace construction (M. Mikkelsen, "Simulation of
// Wrinkled Surfaces Revisited", 2008), written from the description:
//   - per triangle corner, tangent and bitangent from the position/uv
//     derivatives of the triangle (dP = T du + B dv);
//   - both projected into the plane of the vertex normal (Gram-Schmidt);
//   - accumulated per vertex weighted by the corner angle, so a vertex's
//     result does not depend on how its fan is triangulated;
//   - the bitangent sign w such that cross(n, t) * w is the image's "up"
//     (-dP/dv, glTF's uv origin being the top-left corner).
// Not done: MikkTSpace splits a vertex whose corners disagree in orientation
// (a uv mirror seam on a shared vertex); here such a vertex averages them.
// glTF meshes are usually already split at uv seams, where this matters.
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <cstdint>
#include <vector>

namespace pm::detail {

// One tangent (xyz unit, w = +-1) per vertex. `normals` may be empty (face normals are used).
std::vector<glm::vec4> generate_tangents(const std::vector<glm::vec3>& positions, const std::vector<glm::vec3>& normals,
                                         const std::vector<glm::vec2>& uv, const std::vector<std::uint32_t>& indices);

} // namespace pm::detail
