#pragma once
// What a ray hit: position, normals and material, with the geometric normal
// kept apart from the interpolated shading normal.
#include "shading_params.hpp"
#include "surface_textures.hpp"
#include "../geometry/ray.hpp"
#include "../scene/scene_data.hpp"

#include <glm/geometric.hpp>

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

inline Surface make_surface(const SceneData& scene, const Ray& ray, const Hit& hit) {
    const TriangleMesh& mesh = scene.meshes[hit.mesh];
    const std::uint32_t i0 = mesh.indices[3 * hit.triangle], i1 = mesh.indices[3 * hit.triangle + 1],
                        i2 = mesh.indices[3 * hit.triangle + 2];
    const glm::vec3& a = mesh.positions[i0];
    const glm::vec3& b = mesh.positions[i1];
    const glm::vec3& c = mesh.positions[i2];
    Surface s;
    const float w = 1.0f - hit.uv.x - hit.uv.y;
    // Barycentric interpolation is more precise than origin + t dir far from the origin.
    s.p = w * a + hit.uv.x * b + hit.uv.y * c;
    s.ng = glm::normalize(glm::cross(b - a, c - a));
    s.ns = s.ng;
    if (!mesh.normals.empty()) {
        const glm::vec3 n = w * mesh.normals[i0] + hit.uv.x * mesh.normals[i1] + hit.uv.y * mesh.normals[i2];
        const float len = glm::length(n);
        if (len > 1e-6f) {
            glm::vec3 ns = n / len;
            // A shading normal on the far side of the surface would let light leak through.
            if (glm::dot(ns, s.ng) > 0.0f) s.ns = ns;
        }
    }
    s.front = glm::dot(ray.dir, s.ng) < 0.0f;
    s.material = &scene.materials[mesh.material];
    s.params = params_from_factors(*s.material);
    // Textures and vertex colours multiply the factors; the normal map bends ns.
    s.ns = apply_surface_textures(scene, mesh, ray, hit, s.ng, s.ns, s.params);
    if (s.material->unlit) make_unlit(s.params);
    return s;
}

} // namespace pm::detail
