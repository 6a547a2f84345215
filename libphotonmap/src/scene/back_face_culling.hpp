#pragma once
// glTF `doubleSided: false` enables back-face culling: a viewer does not draw
// a triangle seen from behind and shows what lies beyond it. Here that is a
// matter of what the camera sees: camera rays (EmbreeScene::intersect_camera)
// pass through a single-sided triangle met from behind. Every other ray
// (shadow, gather, specular, photon) still meets it, so light never leaks
// through a single-sided wall and an interior seen from outside through its
// walls' backs is lit as it would be from inside. No rule on the other rays
// could do both: the same wall, met from behind, would have to block the sun
// of a room and let a check behind a culled X (NegativeScaleTest) be lit.
//
// Front is the counter-clockwise side in world space: the loader swaps the
// winding of meshes whose node transform mirrors (det < 0), as glTF specifies.
//
// Exception: transmissive materials are not culled. Their back faces are where
// light leaves a solid (KHR_materials_volume) or a single-sided pane, and the
// camera looking into glass sees those from inside.
#include "scene_data.hpp"

#include <glm/geometric.hpp>

#include <cstdint>

namespace pm::detail {

inline bool culls_back_faces(const Material& m) { return !m.double_sided && !(m.transmission > 0.0f); }

// Whether a ray along `dir` meets triangle `triangle` of `mesh` from behind.
inline bool arrives_at_back(const TriangleMesh& mesh, std::uint32_t triangle, const glm::vec3& dir) {
    const glm::vec3& a = mesh.positions[mesh.indices[3 * triangle]];
    const glm::vec3& b = mesh.positions[mesh.indices[3 * triangle + 1]];
    const glm::vec3& c = mesh.positions[mesh.indices[3 * triangle + 2]];
    return glm::dot(dir, glm::cross(b - a, c - a)) > 0.0f;
}

} // namespace pm::detail
