#include "effects_analysis.hpp"

#include "light_sampling.hpp"
#include "../geometry/ray_offset.hpp"
#include "../shading/medium_stack.hpp"
#include "../shading/surface.hpp"

#include <glm/geometric.hpp>
#include <cmath>

namespace pm::detail {

namespace {

constexpr int kProbesPerLight = 4096;
constexpr std::size_t kPointsPerMesh = 64;

// Can light `li` arrive directly at point p on a surface with unit normal n
// (either side counts when the surface is double-sided)?
bool light_reaches_point(const SceneData& scene, std::size_t li, const glm::vec3& p, const glm::vec3& n, Rng& rng) {
    for (int attempt = 0; attempt < 4; ++attempt) {
        const DirectSample s = sample_direct(scene, li, p, {rng.uniform(), rng.uniform(), rng.uniform()});
        if (!(s.irradiance.x + s.irradiance.y + s.irradiance.z > 0.0f)) continue;
        const glm::vec3 side = glm::dot(s.wi, n) >= 0.0f ? n : -n;
        const glm::vec3 origin = offset_ray_origin(p, side);
        if (light_visible(scene, p, origin, s)) return true;
    }
    return false;
}

struct Probe {
    bool any_hit = false;
    bool specular_first = false;
    bool diffuse_reached = false;
};

Probe probe_lights(const SceneData& scene) {
    Probe pr;
    for (std::size_t li = 0; li < scene.lights.size(); ++li) {
        for (int i = 0; i < kProbesPerLight; ++i) {
            Rng rng(0x5eed, RngDomain::analysis, li * kProbesPerLight + std::uint64_t(i));
            const EmittedRay e = sample_emission(scene, li, rng);
            const Ray ray{e.origin, e.dir};
            const Hit hit = scene.bvh->intersect(ray);
            if (!hit.valid()) continue;
            pr.any_hit = true;
            const Material& m = scene.materials[scene.meshes[hit.mesh].material];
            pr.specular_first |= m.is_specular();
            pr.diffuse_reached |= m.is_diffuse();
        }
    }
    return pr;
}

// Direct visibility from any light to points spread over meshes that satisfy `want`.
template <class Pred>
bool lights_see_meshes(const SceneData& scene, Pred want) {
    Rng rng(0x5eed, RngDomain::analysis, 0xffffffffULL);
    for (const TriangleMesh& mesh : scene.meshes) {
        if (!want(scene.materials[mesh.material])) continue;
        const std::size_t n = mesh.triangle_count();
        const std::size_t step = std::max<std::size_t>(1, n / kPointsPerMesh);
        for (std::size_t t = 0; t < n; t += step) {
            const glm::vec3& a = mesh.positions[mesh.indices[3 * t]];
            const glm::vec3& b = mesh.positions[mesh.indices[3 * t + 1]];
            const glm::vec3& c = mesh.positions[mesh.indices[3 * t + 2]];
            const glm::vec3 p = (a + b + c) / 3.0f;
            const glm::vec3 ng = glm::normalize(glm::cross(b - a, c - a));
            for (std::size_t li = 0; li < scene.lights.size(); ++li)
                if (light_reaches_point(scene, li, p, ng, rng)) return true;
        }
    }
    return false;
}

EffectDecision yes(std::string reason) { return {true, std::move(reason)}; }
EffectDecision no(std::string reason) { return {false, std::move(reason)}; }

} // namespace

Effects analyse_effects(const SceneData& scene) {
    Effects fx;
    for (const Light& l : scene.lights) {
        fx.point_lights |= l.type == LightType::point;
        fx.spot_lights |= l.type == LightType::spot;
        fx.directional_lights |= l.type == LightType::directional;
        fx.area_lights |= l.type == LightType::area;
        fx.environment_light |= l.type == LightType::environment;
    }
    bool any_diffuse = false, any_specular = false, any_glossy = false, any_transmissive = false, any_medium = false,
         any_unlit = false;
    for (const TriangleMesh& mesh : scene.meshes) {
        const Material& m = scene.materials[mesh.material];
        any_diffuse |= m.is_diffuse();
        any_specular |= m.is_specular();
        any_glossy |= m.is_glossy();
        any_transmissive |= m.is_transmissive();
        any_unlit |= m.unlit;
        // Clear solids (sigma_a = 0) attenuate nothing: tracking them alone would be wasted work.
        any_medium |= bounds_medium(m) && (m.sigma_a.x > 0.0f || m.sigma_a.y > 0.0f || m.sigma_a.z > 0.0f);
    }

    fx.emission = fx.area_lights ? yes("emissive geometry present: area lights are sampled")
                  : any_unlit   ? yes("unlit surface present (KHR_materials_unlit): its base colour is seen as emitted")
                                : no("no emissive geometry");
    fx.environment = !fx.environment_light ? no("no environment light")
                     : scene.default_light ? yes("the default light: a uniform white environment (the scene has no light)")
                     : yes("environment light " + scene.environment->name() + ": importance sampled, seen by escaping rays");
    fx.refraction = any_transmissive ? yes("transmissive surface present") : no("no transmissive surface");
    fx.media = any_medium ? yes("absorbing volume present: Beer-Lambert on every segment inside it")
                          : no("no absorbing volume");
    fx.glossy = any_glossy ? yes("rough specular surface present") : no("no glossy surface");
    fx.specular = any_specular ? yes("specular, glossy or transmissive surface present")
                               : no("no specular or transmissive surface");

    if (scene.lights.empty()) {
        fx.light_reaches_scene = no("the scene has no lights");
    } else if (scene.meshes.empty()) {
        fx.light_reaches_scene = no("the scene has no geometry");
    } else {
        const Probe pr = probe_lights(scene);
        const bool reaches = pr.any_hit || lights_see_meshes(scene, [](const Material&) { return true; });
        fx.light_reaches_scene = reaches ? yes("light reaches the geometry")
                                         : no("no light reaches any geometry (every light faces away)");
        if (reaches) {
            // Caustic photons are stored only where they land on a diffuse lobe:
            // without one, a caustic map would always come out empty.
            if (!any_specular) fx.caustics = no("no specular or transmissive surface");
            else if (!any_diffuse) fx.caustics = no("no diffuse surface to receive caustics");
            else if (pr.specular_first || lights_see_meshes(scene, [](const Material& m) { return m.is_specular(); }))
                fx.caustics = yes("specular or transmissive surface lit directly by a light");
            else fx.caustics = no("no light reaches a specular or transmissive surface directly");
            fx.diffuse = any_diffuse ? yes("diffuse surface present: global map and final gather")
                                     : no("no diffuse surface");
        }
    }
    if (!fx.light_reaches_scene.enabled) {
        fx.caustics = no(fx.light_reaches_scene.reason);
        fx.diffuse = no(fx.light_reaches_scene.reason);
    }
    return fx;
}

} // namespace pm::detail
