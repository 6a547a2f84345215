#pragma once
// Textures and vertex colours at a hit, multiplied into the hit's
// ShadingParams (glTF: factors multiply textures), and the normal map applied
// to the shading normal. Called by make_surface, so the camera passes and the
// photon tracer see the same textured albedo at every hit.
#include "../shading/shading_params.hpp"
#include "surface_attributes.hpp"
#include "../geometry/ray.hpp"

#include <glm/geometric.hpp>
#include <glm/mat2x2.hpp>

#include <cmath>

namespace pm::detail {

// log2 of the ray cone's footprint in uv units of one uv set, before the
// texture's resolution (Akenine-Moller et al. 2019, eq. 34): the footprint
// width over the hit's obliquity, scaled by sqrt(uv area / world area) of the
// triangle. -inf without a cone (finest level).
inline float uv_footprint_log2(const TriangleMesh& mesh, const std::vector<glm::vec2>& uv, std::uint32_t triangle,
                               float width, float cos_theta) {
    if (!(width > 0.0f) || uv.empty()) return -INFINITY;
    const std::uint32_t i0 = mesh.indices[3 * triangle], i1 = mesh.indices[3 * triangle + 1],
                        i2 = mesh.indices[3 * triangle + 2];
    const glm::vec2 d1 = uv[i1] - uv[i0], d2 = uv[i2] - uv[i0];
    const float uv_area = std::abs(d1.x * d2.y - d1.y * d2.x);
    const float world_area = glm::length(glm::cross(mesh.positions[i1] - mesh.positions[i0],
                                                    mesh.positions[i2] - mesh.positions[i0]));
    if (!(uv_area > 0.0f && world_area > 0.0f)) return -INFINITY;
    const float c = std::max(std::abs(cos_theta), 0.02f);
    return std::log2(width / c) + 0.5f * std::log2(uv_area / world_area);
}

// `ns` is the interpolated shading normal (on the geometric normal's side);
// returns the normal-mapped one (unchanged without a normal texture).
inline glm::vec3 apply_surface_textures(const SceneData& scene, const TriangleMesh& mesh, const Ray& ray,
                                        const Hit& hit, const glm::vec3& ng, glm::vec3 ns, ShadingParams& p) {
    if (scene.material_textures.size() <= mesh.material) return ns;
    const MaterialTextures& mt = scene.material_textures[mesh.material];
    if (!mt.any() && mesh.colors.empty()) return ns;
    const HitAttributes a = hit_attributes(mesh, hit.triangle, hit.uv);
    const float width = ray.cone_width + hit.t * ray.cone_spread;
    const float cos_theta = glm::dot(ray.dir, ng);
    float set_lod[2] = {-INFINITY, -INFINITY};
    if (width > 0.0f) {
        set_lod[0] = uv_footprint_log2(mesh, mesh.uv0, hit.triangle, width, cos_theta);
        set_lod[1] = uv_footprint_log2(mesh, mesh.uv1, hit.triangle, width, cos_theta);
    }
    auto sample = [&](const TextureRef& ref) {
        const Texture& t = scene.textures[std::size_t(ref.texture)];
        // The transform scales uv areas by |det| of its linear part.
        const glm::mat2 lin(ref.transform[0], ref.transform[1]);
        const float det = std::abs(glm::determinant(lin));
        const float lod = set_lod[ref.texcoord] + 0.5f * std::log2(float(t.width()) * float(t.height()) *
                                                                    std::max(det, 1e-12f));
        return t.sample(ref.apply(a.uv[ref.texcoord]), lod);
    };

    glm::vec3 base = glm::vec3(a.color);
    float alpha = mt.base_alpha * a.color.a;
    if (mt.base_color.valid()) {
        const glm::vec4 t = sample(mt.base_color);
        base *= glm::vec3(t);
        alpha *= t.a;
    }
    p.base_color *= base;
    p.alpha = alpha;
    if (mt.metallic_roughness.valid()) {
        const glm::vec4 t = sample(mt.metallic_roughness);
        p.roughness *= t.g; // glTF: G = roughness, B = metalness
        p.metallic *= t.b;
    }
    if (mt.emissive.valid()) p.emission *= glm::vec3(sample(mt.emissive));
    if (mt.transmission.valid()) p.transmission *= sample(mt.transmission).r;
    if (mt.specular.valid()) p.specular_factor *= sample(mt.specular).a;
    if (mt.specular_color.valid()) p.specular_color *= glm::vec3(sample(mt.specular_color));

    if (mt.normal.valid() && !mesh.tangents.empty()) {
        const std::uint32_t i0 = mesh.indices[3 * hit.triangle], i1 = mesh.indices[3 * hit.triangle + 1],
                            i2 = mesh.indices[3 * hit.triangle + 2];
        const glm::vec4 tw = barycentric(mesh.tangents, i0, i1, i2, hit.uv);
        glm::vec3 t = glm::vec3(tw) - ns * glm::dot(ns, glm::vec3(tw));
        const float lt = glm::length(t);
        if (lt > 1e-8f) {
            t /= lt;
            const glm::vec3 b = glm::cross(ns, t) * (tw.w < 0.0f ? -1.0f : 1.0f);
            glm::vec3 m = glm::vec3(sample(mt.normal)) * 2.0f - 1.0f;
            m.x *= mt.normal.scale;
            m.y *= mt.normal.scale;
            const glm::vec3 n = t * m.x + b * m.y + ns * m.z;
            const float ln = glm::length(n);
            // A mapped normal on the far side of the surface would let light leak through.
            if (ln > 1e-8f && glm::dot(n, ng) > 1e-3f * ln) ns = n / ln;
        }
    }
    return ns;
}

} // namespace pm::detail
