#include "integrator.hpp"

#include "environment_direct.hpp"
#include "../scene/environment_light.hpp"

#include "../geometry/ray_offset.hpp"
#include "../photons/radiance_estimate.hpp"
#include "../scene/light_sampling.hpp"
#include "../shading/scatter.hpp"

#include <glm/geometric.hpp>
#include <chrono>
#include <cmath>

namespace pm::detail {

namespace {

constexpr int kMaxFollowBounces = 8;   // specular bounces a gather ray may take to reach a diffuse surface
constexpr int kBranchDepth = 2;        // camera paths split at smooth dielectrics up to this depth

class ScopedClock {
public:
    ScopedClock(ComponentClock& c, ComponentClock::Slot slot) : m_clock(c), m_slot(slot) {
        if (c.active) m_t0 = std::chrono::steady_clock::now(); // h10: sampled timers
    }
    ~ScopedClock() {
        if (!m_clock.active) return;
        m_clock.seconds[m_slot] += std::chrono::duration<double>(std::chrono::steady_clock::now() - m_t0).count();
    }

private:
    ComponentClock& m_clock;
    ComponentClock::Slot m_slot;
    std::chrono::steady_clock::time_point m_t0;
};

Ray spawn(const Surface& s, const glm::vec3& dir) { return Ray{spawn_origin(s.p, s.ng, dir), dir}; }

} // namespace

Integrator::Integrator(const SceneData& scene, const PhotonMapsData& maps, const RenderSettings& settings,
                       const RenderPlan& plan)
    : m_scene(scene), m_maps(maps), m_settings(settings), m_plan(plan),
      m_caustic_radius(float(settings.caustic_radius) * std::max(scene.bounds.diagonal(), 1e-30f)) {}

glm::vec3 Integrator::emitted(const Surface& s) const {
    const ShadingParams& p = s.params;
    if (!any_positive(p.emission) || !m_plan.emitted) return glm::vec3(0.0f);
    return (s.front || p.double_sided) ? p.emission : glm::vec3(0.0f);
}

glm::vec3 Integrator::direct_irradiance(const Surface& s, int area_samples, Rng& rng) const {
    glm::vec3 e(0.0f);
    const glm::vec3 ng = s.ng_facing(), ns = s.ns_facing();
    const glm::vec3 origin = offset_ray_origin(s.p, ng);
    for (std::size_t li = 0; li < m_scene.lights.size(); ++li) {
        const bool area = m_scene.lights[li].type == LightType::area;
        const int n = area ? area_samples : 1;
        if (m_scene.lights[li].type == LightType::environment) { // h9b: environment_direct.hpp (MIS)
            e += environment_irradiance(m_scene, li, s, area_samples, rng);
            continue;
        }
        glm::vec3 sum(0.0f);
        for (int i = 0; i < n; ++i) {
            // Stratified over the light where the count is a square.
            glm::vec3 u(rng.uniform(), rng.uniform(), rng.uniform());
            const glm::vec2 uv = stratify(i, n, {u.x, u.y});
            u = {uv.x, uv.y, u.z};
            const DirectSample ds = sample_direct(m_scene, li, s.p, u);
            const float cos_g = glm::dot(ds.wi, ng);
            const float cos_s = glm::dot(ds.wi, ns);
            if (cos_g <= 0.0f || cos_s <= 0.0f) continue;
            if (!(ds.irradiance.x + ds.irradiance.y + ds.irradiance.z > 0.0f)) continue;
            if (!light_visible(m_scene, s.p, origin, ds)) continue;
            sum += ds.irradiance * cos_s;
        }
        e += sum / float(n);
    }
    return e;
}

glm::vec3 Integrator::caustic_irradiance(const Surface& s) const {
    if (!m_plan.caustic || !m_maps.has_caustic()) return glm::vec3(0.0f);
    const EstimateQuery q{s.p, s.ng_facing(), std::size_t(m_settings.caustic_k), m_caustic_radius,
                          EstimateFilter::cone};
    return estimate_irradiance(*m_maps.caustic_tree, m_maps.caustic, q);
}

std::optional<Integrator::DiffuseEnd> Integrator::follow_to_diffuse(Ray ray, Rng& rng) const {
    glm::vec3 throughput(1.0f);
    for (int bounce = 0; bounce <= kMaxFollowBounces; ++bounce) {
        const Hit hit = m_scene.bvh->intersect(ray);
        if (!hit.valid()) return std::nullopt;
        const Surface s = make_surface(m_scene, ray, hit);
        throughput *= medium_transmittance(s, hit.t);
        const Material& m = *s.material;
        if (m.is_diffuse()) return DiffuseEnd{s, throughput};
        if (!m.is_specular()) return std::nullopt;
        // Pure specular surface: continue by Russian roulette over s and t.
        const Coefficients c = coefficients_at(s, ray.dir);
        const EventChoice ch = choose_event(c, throughput, rng.uniform());
        glm::vec3 dir;
        if (ch.event == Event::specular) {
            const float lobe = sample_specular(s, ray.dir, {rng.uniform(), rng.uniform()}, dir);
            if (!(lobe > 0.0f)) return std::nullopt;
            throughput *= lobe;
        } else if (ch.event == Event::transmit) {
            if (!sample_transmission(s, ray.dir, dir)) return std::nullopt;
        } else {
            return std::nullopt;
        }
        throughput *= ch.weight;
        ray = spawn(s, dir);
    }
    return std::nullopt;
}

glm::vec3 Integrator::gather_irradiance(const Surface& s, int rays, Rng& rng) const {
    if (!m_plan.indirect || !m_maps.has_global() || rays <= 0) return glm::vec3(0.0f);
    glm::vec3 sum(0.0f);
    for (int i = 0; i < rays; ++i) {
        glm::vec2 u(rng.uniform(), rng.uniform());
        u = stratify(i, rays, u);
        const glm::vec3 dir = sample_diffuse(s, u);
        const auto end = follow_to_diffuse(spawn(s, dir), rng);
        if (!end) continue;
        // Radiance leaving the gather point: d/pi times its precomputed irradiance.
        const glm::vec3 e = m_maps.lookup_irradiance(end->surface.p, end->surface.ng_facing());
        sum += end->throughput * nominal_dst(end->surface.params).d * (1.0f / kPi) * e;
    }
    // Cosine-weighted sampling: E = pi * mean(L).
    return sum * (kPi / float(rays));
}

glm::vec3 Integrator::diffuse_radiance(const Surface& s, const glm::vec3&, int depth, Rng& rng) const {
    const glm::vec3 albedo = nominal_dst(s.params).d * (1.0f / kPi);
    glm::vec3 e(0.0f);
    if (m_plan.direct) e += direct_irradiance(s, depth == 0 ? m_settings.area_samples : 1, rng);
    e += cached_caustic_irradiance(s); // h10 cache
    const int rays = depth <= kBranchDepth ? m_settings.gather_rays : std::max(1, m_settings.gather_rays / 4);
    e += cached_gather_irradiance(s, rays, rng); // h10 cache
    return albedo * e;
}

glm::vec3 Integrator::specular_radiance(const Surface& s, const Ray& in, int depth, Rng& rng,
                                        int glossy_samples) const {
    if (depth >= m_settings.max_specular_depth) return glm::vec3(0.0f);
    const Coefficients c = coefficients_at(s, in.dir);
    const bool has_s = max_component(c.s) > 0.0f, has_t = max_component(c.t) > 0.0f;
    if (!has_s && !has_t) return glm::vec3(0.0f);

    auto reflected = [&]() {
        const int n = (s.params.roughness >= kSmoothRoughness && !(s.params.transmission > 0.0f)) ? glossy_samples : 1;
        glm::vec3 sum(0.0f);
        for (int i = 0; i < n; ++i) {
            glm::vec3 dir;
            const float lobe = sample_specular(s, in.dir, {rng.uniform(), rng.uniform()}, dir);
            if (lobe > 0.0f) sum += lobe * radiance(spawn(s, dir), depth + 1, rng);
        }
        return sum / float(n);
    };
    auto transmitted = [&]() {
        glm::vec3 dir;
        if (!sample_transmission(s, in.dir, dir)) return glm::vec3(0.0f);
        return radiance(spawn(s, dir), depth + 1, rng);
    };

    if (depth < kBranchDepth || !(has_s && has_t)) {
        glm::vec3 l(0.0f);
        if (has_s) l += c.s * reflected();
        if (has_t) l += c.t * transmitted();
        return l;
    }
    // Deep in a dielectric: follow one branch, chosen by its weight.
    const float ps = max_component(c.s) / (max_component(c.s) + max_component(c.t));
    if (rng.uniform() < ps) return c.s * reflected() / ps;
    return c.t * transmitted() / (1.0f - ps);
}

glm::vec3 Integrator::radiance(const Ray& ray, int depth, Rng& rng) const {
    const Hit hit = m_scene.bvh->intersect(ray);
    if (!hit.valid()) return m_plan.emitted ? environment_radiance(m_scene, ray.dir) : glm::vec3(0.0f); // h9b
    const Surface s = make_surface(m_scene, ray, hit);
    glm::vec3 l = emitted(s);
    if (s.material->is_diffuse()) l += diffuse_radiance(s, -ray.dir, depth, rng);
    if (s.material->is_specular() && m_plan.specular) l += specular_radiance(s, ray, depth, rng, 1);
    return medium_transmittance(s, hit.t) * l;
}

LayerSample Integrator::sample(const Ray& ray, Rng& rng, ComponentClock& clock) const {
    LayerSample out;
    std::optional<Surface> hit_surface;
    {
        ScopedClock t(clock, ComponentClock::camera);
        const Hit hit = m_scene.bvh->intersect(ray);
        if (!hit.valid()) {
            if (m_plan.emitted) out.emitted = environment_radiance(m_scene, ray.dir); // h9b: the environment seen
            return out;
        }
        hit_surface = make_surface(m_scene, ray, hit);
    }
    const Surface& s = *hit_surface;
    const Material& m = *s.material;
    out.emitted = emitted(s);

    if (m.is_diffuse()) {
        const glm::vec3 albedo = nominal_dst(s.params).d * (1.0f / kPi);
        if (m_plan.direct) {
            ScopedClock t(clock, ComponentClock::direct);
            out.direct = albedo * direct_irradiance(s, m_settings.area_samples, rng);
        }
        if (m_plan.caustic) {
            ScopedClock t(clock, ComponentClock::caustic);
            out.caustic = albedo * cached_caustic_irradiance(s); // h10 cache
        }
        if (m_plan.indirect) {
            ScopedClock t(clock, ComponentClock::indirect);
            out.indirect = albedo * cached_gather_irradiance(s, m_settings.gather_rays, rng); // h10 cache
        }
    }
    if (m.is_specular() && m_plan.specular) {
        ScopedClock t(clock, ComponentClock::specular);
        out.specular = specular_radiance(s, ray, 0, rng, m_settings.glossy_samples);
    }
    if (m_plan.photons) {
        ScopedClock t(clock, ComponentClock::photons);
        Rng view_rng = rng;
        std::optional<DiffuseEnd> end;
        if (m.is_diffuse()) end = DiffuseEnd{s, glm::vec3(1.0f)};
        else end = follow_to_diffuse(ray, view_rng);
        if (end) {
            const glm::vec3 e = m_maps.lookup_irradiance(end->surface.p, end->surface.ng_facing());
            out.photons = end->throughput * nominal_dst(end->surface.params).d * (1.0f / kPi) * e;
        }
    }
    return out;
}

} // namespace pm::detail
