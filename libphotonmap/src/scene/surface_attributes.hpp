#pragma once
// Per-hit vertex attributes (uv sets, COLOR_0) and the material's coverage
// there. Used by make_surface for shading and by the BVH's hit filter for
// alpha MASK cut-outs and BLEND stochastic transparency, so every kind of ray
// (camera, shadow, gather, photon) sees the same holes.
#include "scene_data.hpp"

#include <glm/vec2.hpp>
#include <glm/vec4.hpp>

#include <cstdint>

namespace pm::detail {

struct HitAttributes {
    glm::vec2 uv[2]{glm::vec2(0.0f), glm::vec2(0.0f)};
    glm::vec4 color{1.0f}; // COLOR_0 (1 when absent)
};

template <class T>
T barycentric(const std::vector<T>& v, std::uint32_t i0, std::uint32_t i1, std::uint32_t i2, glm::vec2 b) {
    return (1.0f - b.x - b.y) * v[i0] + b.x * v[i1] + b.y * v[i2];
}

inline HitAttributes hit_attributes(const TriangleMesh& mesh, std::uint32_t triangle, glm::vec2 bary) {
    HitAttributes a;
    const std::uint32_t i0 = mesh.indices[3 * triangle], i1 = mesh.indices[3 * triangle + 1],
                        i2 = mesh.indices[3 * triangle + 2];
    if (!mesh.uv0.empty()) a.uv[0] = barycentric(mesh.uv0, i0, i1, i2, bary);
    if (!mesh.uv1.empty()) a.uv[1] = barycentric(mesh.uv1, i0, i1, i2, bary);
    if (!mesh.colors.empty()) a.color = barycentric(mesh.colors, i0, i1, i2, bary);
    return a;
}

inline glm::vec4 sample_ref(const SceneData& scene, const TextureRef& ref, const HitAttributes& a, float lod) {
    return scene.textures[std::size_t(ref.texture)].sample(ref.apply(a.uv[ref.texcoord]), lod);
}

// baseColor alpha at a hit: factor x texture x COLOR_0 alpha.
inline float hit_alpha(const SceneData& scene, const MaterialTextures& mt, const HitAttributes& a, float lod) {
    float alpha = mt.base_alpha * a.color.a;
    if (mt.base_color.valid()) alpha *= sample_ref(scene, mt.base_color, a, lod).a;
    return alpha;
}

// Emitted radiance of a mesh's material at a point (emissive factor x texture).
inline glm::vec3 emitted_radiance(const SceneData& scene, const TriangleMesh& mesh, std::uint32_t triangle,
                                  glm::vec2 bary) {
    glm::vec3 l = scene.materials[mesh.material].emission;
    if (mesh.material < scene.material_textures.size()) {
        const TextureRef& ref = scene.material_textures[mesh.material].emissive;
        if (ref.valid()) l *= glm::vec3(sample_ref(scene, ref, hit_attributes(mesh, triangle, bary), 0.0f));
    }
    return l;
}

// Whether a candidate hit is a hole: below alphaCutoff for MASK, or with
// probability 1 - alpha for BLEND (`u` uniform in [0, 1), fixed per ray and
// triangle so a ray's answer does not change between queries).
inline bool passes_through(const SceneData& scene, std::uint32_t mesh_index, std::uint32_t triangle, glm::vec2 bary,
                           float u) {
    const TriangleMesh& mesh = scene.meshes[mesh_index];
    const MaterialTextures& mt = scene.material_textures[mesh.material];
    if (mt.alpha_mode == AlphaMode::opaque) return false;
    const float alpha = hit_alpha(scene, mt, hit_attributes(mesh, triangle, bary), 0.0f);
    return mt.alpha_mode == AlphaMode::mask ? alpha < mt.alpha_cutoff : u >= alpha;
}

} // namespace pm::detail
