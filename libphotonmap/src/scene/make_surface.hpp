#pragma once
// The Surface a ray hit: the mesh's position and normals at the hit, its
// material's factors times the textures there. Every pass builds its hits
// here, so the camera passes and the photon tracer see the same surface.
#include "scene_data.hpp"
#include "surface_textures.hpp"
#include "../geometry/ray.hpp"
#include "../shading/shading_params.hpp"
#include "../shading/surface.hpp"

#include <glm/geometric.hpp>

namespace pm::detail {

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
