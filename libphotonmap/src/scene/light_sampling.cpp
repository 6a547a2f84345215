#include "light_sampling.hpp"

#include "../geometry/ray_offset.hpp"
#include "../sampling/warps.hpp"
#include "surface_attributes.hpp"

#include <glm/geometric.hpp>
#include <cmath>
#include <limits>

namespace pm::detail {

namespace {

struct AreaPoint {
    glm::vec3 p;
    glm::vec3 n; // unit geometric normal of the front (CCW) side
    glm::vec3 radiance_over_pdf{0.0f}; // L at p over its pdf by area
    std::size_t triangle = 0;
};

AreaPoint sample_area_point(const SceneData& scene, std::size_t light, glm::vec2 u, float u_tri) {
    const Light& l = scene.lights[light];
    const TriangleMesh& mesh = scene.meshes[l.mesh];
    const std::size_t t = scene.area_samplers[light].triangles.sample(u_tri);
    const glm::vec3& a = mesh.positions[mesh.indices[3 * t]];
    const glm::vec3& b = mesh.positions[mesh.indices[3 * t + 1]];
    const glm::vec3& c = mesh.positions[mesh.indices[3 * t + 2]];
    const glm::vec2 bary = square_to_triangle(u);
    const AreaLightSampler& sampler = scene.area_samplers[light];
    return {a + bary.x * (b - a) + bary.y * (c - a), glm::normalize(glm::cross(b - a, c - a)),
            emitted_radiance(scene, mesh, std::uint32_t(t), bary) * sampler.area_over_pmf[t], t};
}

} // namespace

float directional_disk_radius(const Bounds& bounds) { return std::max(0.5f * bounds.diagonal(), 1e-30f) * 1.001f; }

bool light_visible(const SceneData& scene, const glm::vec3& p, const glm::vec3& origin, const DirectSample& s) {
    if (!std::isfinite(s.distance)) return !scene.bvh->occluded(origin, s.wi, INFINITY);
    const glm::vec3 to_light = p + s.wi * s.distance - origin;
    const float len = glm::length(to_light);
    return len > 0.0f && !scene.bvh->occluded(origin, to_light / len, len * (1.0f - 1e-4f));
}

float spot_falloff(const Light& l, float cos_angle) {
    if (cos_angle >= l.cos_inner) return 1.0f;
    if (cos_angle <= l.cos_outer) return 0.0f;
    const float x = (cos_angle - l.cos_outer) / std::max(1e-6f, l.cos_inner - l.cos_outer);
    return x * x;
}

EmittedRay sample_emission(const SceneData& scene, std::size_t light, Rng& rng) {
    const Light& l = scene.lights[light];
    switch (l.type) {
    case LightType::point: return {l.position, sample_sphere_rejection(rng)};
    case LightType::spot: {
        const Frame3 frame(l.direction);
        for (;;) {
            const glm::vec3 local = square_to_uniform_cone({rng.uniform(), rng.uniform()}, l.cos_outer);
            if (rng.uniform() < spot_falloff(l, local.z)) return {l.position, frame.to_world(local)};
        }
    }
    case LightType::directional: {
        const float radius = directional_disk_radius(scene.bounds);
        const Frame3 frame(l.direction);
        const glm::vec2 d = square_to_disk({rng.uniform(), rng.uniform()}) * radius;
        const glm::vec3 origin = scene.bounds.center() - l.direction * (radius * 1.01f) + frame.s * d.x + frame.t * d.y;
        return {origin, l.direction};
    }
    case LightType::area: {
        const float u_tri = rng.uniform();
        const float u1 = rng.uniform(), u2 = rng.uniform();
        AreaPoint ap = sample_area_point(scene, light, {u1, u2}, u_tri);
        const bool two_sided = scene.materials[scene.meshes[l.mesh].material].double_sided;
        if (two_sided && rng.uniform() < 0.5f) ap.n = -ap.n;
        const glm::vec3 dir = Frame3(ap.n).to_world(square_to_cosine_hemisphere({rng.uniform(), rng.uniform()}));
        // Photon power Phi / N x (L / pdf) / sum(L A): exactly 1 for an untextured emitter.
        const glm::vec3& integral = scene.area_samplers[light].power_integral;
        glm::vec3 scale(0.0f);
        for (int c = 0; c < 3; ++c) scale[c] = integral[c] > 0.0f ? ap.radiance_over_pdf[c] / integral[c] : 0.0f;
        return {offset_ray_origin(ap.p, ap.n), glm::normalize(dir), scale};
    }
    case LightType::environment: { // environment_map.hpp
        const EnvironmentSample es = scene.environment->sample({rng.uniform(), rng.uniform()});
        const float radius = directional_disk_radius(scene.bounds);
        const Frame3 frame(es.dir);
        const glm::vec2 d = square_to_disk({rng.uniform(), rng.uniform()}) * radius;
        const glm::vec3 origin = scene.bounds.center() + es.dir * (radius * 1.01f) + frame.s * d.x + frame.t * d.y;
        // Power share L / (pdf * integral of L) per channel: its mean over samples is 1.
        const glm::vec3& total = scene.environment->integral();
        glm::vec3 weight(0.0f);
        for (int c = 0; c < 3; ++c)
            if (es.pdf > 0.0f && total[c] > 0.0f) weight[c] = es.radiance[c] / (es.pdf * total[c]);
        return {origin, -es.dir, weight};
    }
    }
    return {l.position, {0, 0, 1}};
}

DirectSample sample_direct(const SceneData& scene, std::size_t light, const glm::vec3& p, glm::vec3 u) {
    const Light& l = scene.lights[light];
    DirectSample s;
    switch (l.type) {
    case LightType::point:
    case LightType::spot: {
        const glm::vec3 d = l.position - p;
        const float d2 = glm::dot(d, d);
        if (!(d2 > 0.0f)) return s;
        s.distance = std::sqrt(d2);
        s.wi = d / s.distance;
        const float falloff = l.type == LightType::spot ? spot_falloff(l, glm::dot(-s.wi, l.direction)) : 1.0f;
        s.irradiance = l.intensity * (falloff / d2);
        return s;
    }
    case LightType::directional:
        s.wi = -l.direction;
        s.distance = std::numeric_limits<float>::infinity();
        s.irradiance = l.intensity;
        return s;
    case LightType::area: {
        AreaPoint ap = sample_area_point(scene, light, {u.x, u.y}, u.z);
        const glm::vec3 d = ap.p - p;
        const float d2 = glm::dot(d, d);
        if (!(d2 > 0.0f)) return s;
        s.distance = std::sqrt(d2);
        s.wi = d / s.distance;
        float cos_l = -glm::dot(s.wi, ap.n);
        const bool two_sided = scene.materials[scene.meshes[l.mesh].material].double_sided;
        if (two_sided) cos_l = std::abs(cos_l);
        if (cos_l <= 0.0f) return s;
        // Triangle t with pmf p_t, uniform in it: pdf_area = p_t / A_t, so
        // E = L(x) cos_l A_t / (p_t d^2) (times cos at p by the caller).
        const float area_over_pmf = scene.area_samplers[light].area_over_pmf[ap.triangle];
        s.irradiance = ap.radiance_over_pdf * (cos_l / d2);
        s.radiance = ap.radiance_over_pdf / area_over_pmf;
        s.pdf = d2 / (cos_l * area_over_pmf);
        return s;
    }
    case LightType::environment: { // environment_map.hpp: u.xy picks the direction
        const EnvironmentSample es = scene.environment->sample({u.x, u.y});
        if (!(es.pdf > 0.0f)) return s;
        s.wi = es.dir;
        s.distance = std::numeric_limits<float>::infinity();
        s.irradiance = es.radiance / es.pdf;
        s.pdf = es.pdf;
        return s;
    }
    }
    return s;
}

float light_pdf(const SceneData& scene, std::size_t light, const glm::vec3& p, const LightHit& hit) {
    const Light& l = scene.lights[light];
    if (l.type != LightType::area || !std::isfinite(hit.distance)) return 0.0f;
    (void)p;
    const AreaLightSampler& sampler = scene.area_samplers[light];
    if (hit.triangle >= sampler.area_over_pmf.size()) return 0.0f;
    float cos_l = -glm::dot(hit.wi, hit.n);
    if (scene.materials[scene.meshes[l.mesh].material].double_sided) cos_l = std::abs(cos_l);
    if (cos_l <= 0.0f || !(sampler.area_over_pmf[hit.triangle] > 0.0f)) return 0.0f;
    // Triangle by its pmf, uniform in it: pdf_area = p_t / A_t.
    return hit.distance * hit.distance / (cos_l * sampler.area_over_pmf[hit.triangle]);
}

} // namespace pm::detail
