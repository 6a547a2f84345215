// What a loaded scene derives from its meshes, materials and lights before
// any pass reads it: bounds, area lights and their samplers, light powers,
// the default camera, the BVH and the effects the scene calls for.
#include "scene_data.hpp"

#include "effects_analysis.hpp"
#include "environment_light.hpp"
#include "light_sampling.hpp"
#include "material_hit_filter.hpp"
#include "../sampling/warps.hpp"
#include "surface_attributes.hpp"

#include <glm/geometric.hpp>
#include <glm/mat2x2.hpp>
#include <glm/matrix.hpp>

#include <cmath>

namespace pm::detail {

namespace {

Camera default_camera(const Bounds& b) {
    // Look at the scene from +Z so that its bounding sphere fills the view. A
    // scene flat in y (a floor, TwoSidedPlane) or in x would be seen edge-on
    // from there, as a line: it is looked at from 45 degrees above (or from
    // the side) instead, front still towards +Z.
    const float radius = std::max(0.5f * b.diagonal(), 1e-6f);
    const float yfov = 0.8f;
    const glm::vec3 extent = b.hi - b.lo;
    constexpr float kFlat = 0.05f; // thinner than this fraction of the scene's width
    glm::vec3 from(0.0f, 0.0f, 1.0f);
    if (extent.y < kFlat * std::max(extent.x, extent.z)) from = glm::normalize(glm::vec3(0.0f, 1.0f, 1.0f));
    else if (extent.x < kFlat * std::max(extent.y, extent.z)) from = glm::normalize(glm::vec3(1.0f, 0.0f, 1.0f));
    const glm::vec3 eye = b.center() + from * (radius / std::sin(0.5f * yfov) * 1.05f);
    Camera c = Camera::look_at(eye, b.center(), glm::vec3(0, 1, 0), yfov);
    c.name = "default";
    return c;
}

// Mean of the emissive texture over triangle t: a 4 x 4 stratified set of
// points, each read at the mip level of a sixteenth of the triangle.
glm::vec3 mean_emissive_texture(const SceneData& d, const TriangleMesh& mesh, std::size_t t, const TextureRef& ref) {
    const Texture& tex = d.textures[std::size_t(ref.texture)];
    const auto& uv = ref.texcoord == 0 ? mesh.uv0 : mesh.uv1;
    float lod = 0.0f;
    if (!uv.empty()) {
        const glm::vec2 d1 = uv[mesh.indices[3 * t + 1]] - uv[mesh.indices[3 * t]];
        const glm::vec2 d2 = uv[mesh.indices[3 * t + 2]] - uv[mesh.indices[3 * t]];
        const glm::mat2 lin(ref.transform[0], ref.transform[1]);
        const float texels = std::abs(d1.x * d2.y - d1.y * d2.x) * std::abs(glm::determinant(lin)) *
                             float(tex.width()) * float(tex.height()) / 16.0f;
        lod = texels > 1.0f ? 0.5f * std::log2(texels) : 0.0f;
    }
    glm::vec3 sum(0.0f);
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) {
            const glm::vec2 bary = square_to_triangle({(i + 0.5f) / 4.0f, (j + 0.5f) / 4.0f});
            sum += glm::vec3(sample_ref(d, ref, hit_attributes(mesh, std::uint32_t(t), bary), lod));
        }
    return sum / 16.0f;
}

// Every mesh with an emissive material becomes one area light; its triangles
// are picked by power (area x mean radiance), so a textured emitter's bright
// parts get the samples.
void add_area_lights(SceneData& d) {
    d.area_samplers.resize(d.lights.size());
    for (std::size_t m = 0; m < d.meshes.size(); ++m) {
        const TriangleMesh& mesh = d.meshes[m];
        const Material& mat = d.materials[mesh.material];
        if (!mat.is_emissive()) continue;
        const TextureRef* tex = mesh.material < d.material_textures.size() &&
                                        d.material_textures[mesh.material].emissive.valid()
                                    ? &d.material_textures[mesh.material].emissive
                                    : nullptr;
        const std::size_t n = mesh.triangle_count();
        std::vector<double> areas(n), power(n);
        std::vector<glm::vec3> radiance(n, mat.emission);
        double total = 0.0;
        glm::dvec3 sum_la(0.0);
        for (std::size_t t = 0; t < n; ++t) {
            const glm::vec3& a = mesh.positions[mesh.indices[3 * t]];
            const glm::vec3& b = mesh.positions[mesh.indices[3 * t + 1]];
            const glm::vec3& c = mesh.positions[mesh.indices[3 * t + 2]];
            areas[t] = 0.5 * double(glm::length(glm::cross(b - a, c - a)));
            if (tex) radiance[t] *= mean_emissive_texture(d, mesh, t, *tex);
            power[t] = areas[t] * double(radiance[t].x + radiance[t].y + radiance[t].z);
            total += areas[t];
            sum_la += glm::dvec3(radiance[t]) * areas[t];
        }
        double power_total = 0.0;
        for (const double p : power) power_total += p;
        if (!(total > 0.0) || !(power_total > 0.0)) continue;
        // 0.9 by power, 0.1 by area (defensive: a triangle whose 16-point mean
        // missed a bright texel keeps a chance).
        std::vector<double> mix(n);
        for (std::size_t t = 0; t < n; ++t) mix[t] = 0.9 * power[t] / power_total + 0.1 * areas[t] / total;
        AreaLightSampler sampler{Distribution1D(mix), std::vector<float>(n, 0.0f), glm::vec3(sum_la)};
        for (std::size_t t = 0; t < n; ++t) {
            const double pmf = sampler.triangles.pmf(t);
            if (pmf > 0.0) sampler.area_over_pmf[t] = float(areas[t] / pmf);
        }
        Light l;
        l.type = LightType::area;
        l.name = mesh.name;
        l.mesh = std::uint32_t(m);
        l.area = float(total);
        l.intensity = glm::vec3(sum_la / total); // mean radiance: power = pi L A (x2 when double-sided)
        d.lights.push_back(l);
        d.area_samplers.push_back(std::move(sampler));
    }
}

} // namespace

void finalize_scene(SceneData& d) {
    // Bounds over all geometry (and punctual light positions, so that lights
    // outside the geometry still lie inside the scene's extent).
    glm::vec3 lo(INFINITY), hi(-INFINITY);
    for (const TriangleMesh& m : d.meshes) {
        for (std::size_t i = 0; i < m.vertex_count(); ++i) {
            lo = glm::min(lo, m.positions[i]);
            hi = glm::max(hi, m.positions[i]);
        }
        d.triangles += m.triangle_count();
    }
    if (d.meshes.empty()) {
        lo = glm::vec3(-1.0f);
        hi = glm::vec3(1.0f);
        d.warnings.push_back("the scene has no geometry");
    }
    d.bounds = {lo, hi};

    add_area_lights(d);
    add_environment_light(d); // environment.hpp: after area lights, so that the default light sees them
    const float disk = directional_disk_radius(d.bounds); // where directional photons leave from
    for (std::size_t i = 0; i < d.lights.size(); ++i) {
        Light& l = d.lights[i];
        switch (l.type) {
        case LightType::point: l.power = 4.0f * kPi * l.intensity; break;
        case LightType::spot:
            // Integral of the glTF smooth falloff over the cone, exactly.
            l.power = 2.0f * kPi * l.intensity * ((l.cos_inner - l.cos_outer) / 3.0f + (1.0f - l.cos_inner));
            break;
        case LightType::directional: l.power = l.intensity * kPi * disk * disk; break;
        case LightType::area: {
            const float sides = d.materials[d.meshes[l.mesh].material].double_sided ? 2.0f : 1.0f;
            l.power = l.intensity * kPi * l.area * sides;
            break;
        }
        case LightType::environment: l.power = d.environment->integral() * kPi * disk * disk; break;
        }
    }
    if (d.lights.empty()) d.warnings.push_back("the scene has no lights: every image will be black");
    if (d.cameras.empty()) d.cameras.push_back(default_camera(d.bounds));

    d.material_textures.resize(d.materials.size()); // scenes built in code have no texture bindings
    d.bvh = std::make_unique<EmbreeScene>(d.meshes, std::make_unique<MaterialHitFilter>(d));
    d.bytes = d.bvh->bytes();
    for (const TriangleMesh& m : d.meshes)
        d.bytes += m.positions.size() * sizeof(glm::vec3) + m.normals.size() * sizeof(glm::vec3) +
                   m.indices.size() * sizeof(std::uint32_t) + (m.uv0.size() + m.uv1.size()) * sizeof(glm::vec2) +
                   (m.colors.size() + m.tangents.size()) * sizeof(glm::vec4);
    d.bytes += texture_bytes(d.textures);
    if (d.environment) d.bytes += d.environment->bytes();
    d.effects = analyse_effects(d);
}

} // namespace pm::detail
