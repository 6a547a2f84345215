#include "environment_direct.hpp"

#include "../geometry/ray_offset.hpp"
#include "../sampling/warps.hpp"
#include "../scene/light_sampling.hpp"

#include <glm/geometric.hpp>
#include <algorithm>
#include <cmath>

namespace pm::detail {

namespace {

// Both estimators' view of the surface: normals facing the viewer, the
// offset origin of shadow rays and the cosine lobe's frame.
struct Vertex {
    glm::vec3 ng, ns, origin;
    Frame3 frame;
    explicit Vertex(const Surface& s)
        : ng(s.ng_facing()), ns(s.ns_facing()), origin(offset_ray_origin(s.p, ng)), frame(ns) {}
};

} // namespace

EnvironmentDirect environment_direct(const SceneData& scene, std::size_t light, const Surface& s,
                                     const GltfBsdf* bsdf, int rounds, Rng& rng) {
    const EnvironmentMap& env = *scene.environment;
    const Vertex v(s);
    rounds = std::max(1, rounds);
    EnvironmentDirect out;
    // f |cos| of the diffuse lobe, or cos / pi without a BSDF.
    const auto lobe = [&](const glm::vec3& wi, float cos_ns) {
        return bsdf ? bsdf->eval_diffuse(wi) : glm::vec3(cos_ns / kPi);
    };
    // A constant environment is sampled best by the cosine alone (no variance
    // but visibility's): its own strategy then gets weight zero.
    const bool use_light = !env.is_constant();
    for (int i = 0; i < rounds; ++i) {
        // The environment's own sample.
        const glm::vec2 ul = stratify(i, rounds, {rng.uniform(), rng.uniform()});
        const DirectSample ds = use_light ? sample_direct(scene, light, s.p, {ul.x, ul.y, 0.0f}) : DirectSample{};
        const float cos_s = glm::dot(ds.wi, v.ns);
        if (use_light && ds.pdf > 0.0f && cos_s > 0.0f && glm::dot(ds.wi, v.ng) > 0.0f &&
            ds.irradiance.x + ds.irradiance.y + ds.irradiance.z > 0.0f && light_visible(scene, s.p, v.origin, ds)) {
            const float w = power_heuristic(ds.pdf, cos_s / kPi);
            out.irradiance += ds.irradiance * cos_s * w;
            out.diffuse += ds.irradiance * lobe(ds.wi, cos_s) * w;
        }

        // The cosine lobe's sample; directions below the geometric surface carry nothing.
        const glm::vec2 uc = stratify(i, rounds, {rng.uniform(), rng.uniform()});
        const glm::vec3 local = square_to_cosine_hemisphere(uc);
        const glm::vec3 wi = glm::normalize(v.frame.to_world(local));
        const float pdf_c = local.z / kPi;
        if (!(pdf_c > 0.0f) || glm::dot(wi, v.ng) <= 0.0f) continue;
        const glm::vec3 l = env.radiance(wi);
        if (!(l.x + l.y + l.z > 0.0f) || scene.bvh->occluded(v.origin, wi, INFINITY)) continue;
        const float w = use_light ? power_heuristic(pdf_c, env.pdf(wi)) : 1.0f;
        out.irradiance += l * (kPi * w); // L cos / pdf_c = pi L
        out.diffuse += l * lobe(wi, local.z) * (w / pdf_c);
    }
    out.irradiance /= float(rounds);
    out.diffuse /= float(rounds);
    return out;
}

float environment_light_pdf(const SceneData& scene, const glm::vec3& wi, const glm::vec3& ns) {
    const EnvironmentMap& env = *scene.environment;
    if (!env.is_constant()) return env.pdf(wi);
    return std::max(0.0f, glm::dot(wi, ns)) / kPi;
}

glm::vec3 environment_glossy(const SceneData& scene, std::size_t light, const Surface& s, const GltfBsdf& bsdf,
                             int rounds, float bsdf_count, bool mis, Rng& rng) {
    const EnvironmentMap& env = *scene.environment;
    const Vertex v(s);
    rounds = std::max(1, rounds);
    glm::vec3 sum(0.0f);
    for (int i = 0; i < rounds; ++i) {
        const glm::vec2 u = stratify(i, rounds, {rng.uniform(), rng.uniform()});
        glm::vec3 wi, l_over_pdf;
        float pdf;
        if (env.is_constant()) {
            const glm::vec3 local = square_to_cosine_hemisphere(u);
            wi = glm::normalize(v.frame.to_world(local));
            pdf = local.z / kPi;
            if (!(pdf > 0.0f)) continue;
            l_over_pdf = env.radiance(wi) / pdf;
        } else {
            const DirectSample ds = sample_direct(scene, light, s.p, {u.x, u.y, 0.0f});
            wi = ds.wi;
            pdf = ds.pdf;
            l_over_pdf = ds.irradiance;
        }
        if (!(pdf > 0.0f) || glm::dot(wi, v.ng) <= 0.0f || !(l_over_pdf.x + l_over_pdf.y + l_over_pdf.z > 0.0f)) continue;
        glm::vec3 f = bsdf.eval_glossy(wi); // f cos
        if (!(f.x + f.y + f.z > 0.0f)) continue;
        if (scene.bvh->occluded(v.origin, wi, INFINITY)) continue;
        if (mis) f *= power_heuristic(float(rounds), pdf, bsdf_count, bsdf.pdf_glossy(wi));
        sum += f * l_over_pdf;
    }
    return sum / float(rounds);
}

} // namespace pm::detail
