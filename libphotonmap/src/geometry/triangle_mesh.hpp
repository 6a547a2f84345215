#pragma once
// A world-space triangle mesh with its per-vertex attributes: what the loader
// builds, the BVH indexes and every hit interpolates.
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace pm::detail {

struct TriangleMesh {
    std::string name;               // "mesh 3 primitive 0 (node 'floor')"
    std::vector<glm::vec3> positions; // world space; one spare element pads for Embree
    std::vector<glm::vec3> normals;   // world space, unit, one per vertex
    // Optional per-vertex attributes (empty when absent), one per vertex.
    std::vector<glm::vec2> uv0, uv1;  // TEXCOORD_0, TEXCOORD_1
    std::vector<glm::vec4> colors;    // COLOR_0 as linear RGBA (vec3 colours get alpha 1)
    std::vector<glm::vec4> tangents;  // world-space xyz + bitangent sign w (TANGENT, or generated)
    std::vector<std::uint32_t> indices; // 3 per triangle
    std::uint32_t material = 0;       // index into the scene's materials
    std::size_t triangle_count() const { return indices.size() / 3; }
    // The loader appends one padding element to positions once a mesh is complete.
    std::size_t vertex_count() const { return positions.empty() ? 0 : positions.size() - 1; }
};

} // namespace pm::detail
