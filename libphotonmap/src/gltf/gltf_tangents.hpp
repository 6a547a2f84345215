#pragma once
// Tangents for normal mapping when a primitive has no TANGENT attribute,
// following Mikkelsen's MikkTSpace construction (M. Mikkelsen, "Simulation of
// Wrinkled Surfaces Revisited", 2008), written from the description:
//   - per triangle corner, tangent and bitangent from the position/uv
//     derivatives of the triangle (dP = T du + B dv);
//   - both projected into the plane of the vertex normal (Gram-Schmidt);
//   - accumulated per vertex weighted by the corner angle, so a vertex's
//     result does not depend on how its fan is triangulated;
//   - a vertex whose triangles disagree in orientation (the sign of their uv
//     area: a mirrored uv layout meeting an unmirrored one on shared
//     vertices) is split in two, one per orientation, as MikkTSpace does:
//     averaging T and -T would leave a tangent that belongs to neither side;
//   - the bitangent sign w such that cross(n, t) * w is the image's "up"
//     (-dP/dv, glTF's uv origin being the top-left corner).
// Not done: MikkTSpace's handling of degenerate uv triangles beyond taking no
// part in the tangent (they join the vertex's first orientation).
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <cstdint>
#include <vector>

namespace pm::detail {

struct GeneratedTangents {
    // One tangent (xyz unit, w = +-1) per vertex, the split copies included.
    std::vector<glm::vec4> tangents;
    // Vertices the split appended, in order: copies[k] is the vertex that
    // vertex positions.size() + k copies (every attribute but the tangent).
    std::vector<std::uint32_t> copies;
};

// `normals` may be empty (face normals are used). `indices` is rewritten where
// a triangle corner moves to a split copy.
GeneratedTangents generate_tangents(const std::vector<glm::vec3>& positions, const std::vector<glm::vec3>& normals,
                                    const std::vector<glm::vec2>& uv, std::vector<std::uint32_t>& indices);

} // namespace pm::detail
