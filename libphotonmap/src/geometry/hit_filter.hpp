#pragma once
// What the BVH asks about candidate hits of the meshes it indexes, answered by
// the layer that knows their materials (scene/material_hit_filter.hpp): the
// BVH stays pure geometry, and every kind of ray sees the same holes.
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <cstdint>

namespace pm::detail {

class HitFilter {
public:
    virtual ~HitFilter() = default;

    // Whether any candidate hit of mesh `mesh` may be a hole; asked once per
    // mesh when the BVH is built, so meshes without holes cost nothing per ray.
    virtual bool has_holes(std::uint32_t mesh) const = 0;
    // Whether the candidate hit (`bary`: barycentrics of vertices 1 and 2) is a
    // hole every query passes through. `u` is uniform in [0, 1) and fixed per
    // ray and triangle, so a ray's answer does not change between queries.
    virtual bool is_hole(std::uint32_t mesh, std::uint32_t triangle, glm::vec2 bary, float u) const = 0;
    // Whether a camera ray along `dir` passes through the candidate hit
    // (EmbreeScene::intersect_camera); other rays are not asked.
    virtual bool hidden_from_camera(std::uint32_t mesh, std::uint32_t triangle, const glm::vec3& dir) const = 0;
};

} // namespace pm::detail
