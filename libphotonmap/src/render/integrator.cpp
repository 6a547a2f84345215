#include "integrator.hpp"

#include "environment_direct.hpp"
#include "../scene/environment_light.hpp"

#include "../geometry/ray_offset.hpp"
#include "../photons/radiance_estimate.hpp"
#include "../scene/light_sampling.hpp"
#include "../scene/medium_probe.hpp"
#include "../shading/fresnel.hpp"
#include "../shading/scatter.hpp"
#include "../sampling/warps.hpp"

#include <glm/geometric.hpp>
#include <atomic>
#include <algorithm>
#include <chrono>
#include <cmath>

namespace pm::detail {

namespace {

constexpr int kBranchDepth = 2;   // camera paths split at smooth dielectrics up to this depth
constexpr int kMinDepth = 5;      // Russian roulette on camera and gather paths from this bounce on
constexpr int kGatherCap = 64;    // safety cap on a gather ray's specular continuations
// Glossy lobes at least this rough blur what they reflect enough for the
// estimates of Integrator::radiance's "approximate evaluation" (see there).
constexpr float kRoughLobe = 0.4f;

class ScopedClock {
public:
    ScopedClock(ComponentClock& c, std::size_t slot) : m_clock(c), m_slot(slot) {
        if (c.active) m_t0 = std::chrono::steady_clock::now(); // sampled timers: 1 sample in 16 reads the clock
    }
    ~ScopedClock() {
        if (!m_clock.active) return;
        m_clock.seconds[m_slot] += std::chrono::duration<double>(std::chrono::steady_clock::now() - m_t0).count();
    }

private:
    ComponentClock& m_clock;
    std::size_t m_slot;
    std::chrono::steady_clock::time_point m_t0;
};

Ray spawn(const Surface& s, const glm::vec3& dir) { return Ray{spawn_origin(s.p, s.ng, dir), dir}; }

// Radiance refracted from the medium `beyond` into `here` (a camera or gather
// path crossing from here into beyond): L / n^2 is invariant along a ray, so
// it arrives scaled by (n_here / n_beyond)^2; flux (photons) is not. The
// indices are the paths' media, not the surface's sides, so a crossing the
// path could not have made (a face skipped where two solids share it, or
// leaving a solid it never entered) changes nothing, and the factors along a
// path multiply to (n_camera / n_end)^2 whatever its geometry.
float radiance_scale(const MediumStack& here, const MediumStack& beyond) {
    const float n_here = here.innermost() ? here.innermost()->ior : 1.0f;
    const float n_beyond = beyond.innermost() ? beyond.innermost()->ior : 1.0f;
    return (n_here * n_here) / (n_beyond * n_beyond);
}

// Russian roulette past kMinDepth: survive with the throughput's max channel
// (at most 1). Returns the survival probability, 0 when the path ends.
float survive(int depth, const glm::vec3& beta, Rng& rng) {
    if (depth < kMinDepth) return 1.0f;
    const float q = std::min(1.0f, max_component(beta));
    if (!(q > 0.0f) || rng.uniform() >= q) return 0.0f;
    return q;
}

} // namespace

Integrator::Integrator(const SceneData& scene, const PhotonMapsData& maps, const RenderSettings& settings,
                       const RenderPlan& plan, const IntegratorOptions& options)
    : m_scene(scene), m_maps(maps), m_settings(settings), m_plan(plan), m_options(options),
      m_caustic_radius(float(settings.caustic_radius) * std::max(scene.bounds.diagonal(), 1e-30f)),
      m_light_of_mesh(scene.meshes.size(), -1), m_media(scene.effects.media.enabled) {
    static std::atomic<std::uint64_t> next_id{1};
    m_id = next_id.fetch_add(1, std::memory_order_relaxed);
    m_bsdf.multiple_scattering = maps.settings.energy_compensation;
    // A solid dielectric changes the radiance crossing it (radiance_scale): paths track
    // their media then too, even where nothing absorbs.
    for (const TriangleMesh& mesh : scene.meshes)
        if (bounds_medium(scene.materials[mesh.material])) m_media = true;
    for (std::size_t i = 0; i < scene.lights.size(); ++i)
        if (scene.lights[i].type == LightType::area) m_light_of_mesh[scene.lights[i].mesh] = int(i);
}

float Integrator::escaped_weight(const Ray& ray, const RayOrigin& origin) const {
    // Found by sampling a glossy lobe: direct_light() sampled the environment there too.
    if (!(origin.bsdf_pdf > 0.0f) || !m_scene.environment || !m_plan[Layer::direct] ||
        m_options.glossy == GlossyStrategy::bsdf ||
        !environment_glossy_wanted(*m_scene.environment, origin.lobe_roughness))
        return 1.0f;
    if (m_options.glossy == GlossyStrategy::light) return 0.0f;
    return power_heuristic(origin.bsdf_count, origin.bsdf_pdf, origin.light_count,
                           environment_light_pdf(m_scene, ray.dir, origin.normal));
}

glm::vec3 Integrator::emitted(const Surface& s, const Ray& ray, const Hit& hit, const RayOrigin& origin) const {
    const ShadingParams& p = s.params;
    if (!m_plan[Layer::emitted] || !any_positive(p.emission)) return glm::vec3(0.0f);
    if (!(s.front || p.double_sided)) return glm::vec3(0.0f);
    // Found by sampling a glossy lobe: next-event estimation sampled this emitter too.
    if (origin.bsdf_pdf > 0.0f && m_plan[Layer::direct] && m_options.glossy != GlossyStrategy::bsdf) {
        if (m_options.glossy == GlossyStrategy::light) return glm::vec3(0.0f);
        const int light = m_light_of_mesh[hit.mesh];
        if (light >= 0) {
            const float pdf_l = light_pdf(m_scene, std::size_t(light), origin.from, {ray.dir, hit.t, s.ng, hit.triangle});
            return p.emission * power_heuristic(origin.bsdf_count, origin.bsdf_pdf, origin.light_count, pdf_l);
        }
    }
    return p.emission;
}

Integrator::Direct Integrator::direct_light(const Surface& s, const GltfBsdf& bsdf, int area_samples,
                                            int glossy_samples, const MediumStack& medium, Rng& rng) const {
    Direct out;
    if (!m_plan[Layer::direct]) return out;
    const bool want_diffuse = bsdf.has_diffuse();
    const bool want_glossy = bsdf.glossy() && bsdf.has_specular() && m_plan[Layer::specular] &&
                             m_options.glossy != GlossyStrategy::bsdf;
    if (!want_diffuse && !want_glossy) return out;
    const glm::vec3 ng = s.ng_facing();
    const glm::vec3 origin = offset_ray_origin(s.p, ng);
    for (std::size_t li = 0; li < m_scene.lights.size(); ++li) {
        const bool area = m_scene.lights[li].type == LightType::area;
        const int n = area ? area_samples : 1;
        if (m_scene.lights[li].type == LightType::environment) { // environment_direct.hpp: importance-sampled, MIS with cosine samples
            // The diffuse lobe by its own evaluation against each sample; a sampled glossy lobe by
            // next-event estimation weighed against its BSDF samples (which weigh themselves in
            // radiance()'s miss), one nothing samples (glossy_samples 0) as its albedo / pi E.
            // Inside an absorbing medium nothing reaches infinity (an unoccluded ray means an open volume).
            const bool glossy_here = want_glossy && glossy_samples == 0;
            const glm::vec3 t_inf = medium.transmittance(INFINITY);
            if (want_diffuse || glossy_here) {
                const EnvironmentDirect e =
                    environment_direct(m_scene, li, s, want_diffuse ? &bsdf : nullptr, area_samples, rng);
                if (want_diffuse) out.diffuse += t_inf * e.diffuse;
                if (glossy_here) out.glossy += bsdf.albedo().s * (1.0f / kPi) * t_inf * e.irradiance;
            }
            if (want_glossy && glossy_samples > 0 && any_positive(t_inf) &&
                environment_glossy_wanted(*m_scene.environment, bsdf.roughness()))
                out.glossy += t_inf * environment_glossy(m_scene, li, s, bsdf, area_samples, float(glossy_samples),
                                                         m_options.glossy == GlossyStrategy::mis, rng);
            continue;
        }
        Direct sum;
        for (int i = 0; i < n; ++i) {
            // Stratified over the light where the count is a square.
            glm::vec3 u(rng.uniform(), rng.uniform(), rng.uniform());
            const glm::vec2 uv = stratify(i, n, {u.x, u.y});
            u = {uv.x, uv.y, u.z};
            const DirectSample ds = sample_direct(m_scene, li, s.p, u);
            if (glm::dot(ds.wi, ng) <= 0.0f) continue;
            if (!(ds.irradiance.x + ds.irradiance.y + ds.irradiance.z > 0.0f)) continue;
            const glm::vec3 fd = want_diffuse ? bsdf.eval_diffuse(ds.wi) : glm::vec3(0.0f);
            glm::vec3 fg = want_glossy ? bsdf.eval_glossy(ds.wi) : glm::vec3(0.0f);
            if (!any_positive(fd) && !any_positive(fg)) continue;
            if (!light_visible(m_scene, s.p, origin, ds)) continue;
            if (ds.pdf > 0.0f && any_positive(fg) && m_options.glossy == GlossyStrategy::mis)
                fg *= power_heuristic(float(n), ds.pdf, float(glossy_samples), bsdf.pdf_glossy(ds.wi));
            // Shadow rays stop at transmissive surfaces (light through glass is the caustic map's), so an
            // unoccluded one ran entirely in this vertex's medium.
            const glm::vec3 e = ds.irradiance * medium.transmittance(ds.distance);
            sum.diffuse += fd * e;
            sum.glossy += fg * e;
        }
        out.diffuse += sum.diffuse / float(n);
        out.glossy += sum.glossy / float(n);
    }
    return out;
}

// With a radius guide the disc's photons are all summed: asked for this many,
// which a disc shrunk from the guide's k-NN one holds only where this map is
// far denser than the guide's.
constexpr std::size_t kFixedRadiusK = 256;

glm::vec3 Integrator::caustic_irradiance(const Surface& s) const {
    if (!m_plan[Layer::caustic] || !m_maps.has_caustic()) return glm::vec3(0.0f);
    const glm::vec3 n = s.ng_facing();
    if (const PhotonMapsData* guide = m_plan.radius_guide) {
        const float r = guide->caustic_disc_radius(s.p, n, m_settings.caustic_k, m_caustic_radius) * m_plan.radius_scale;
        return estimate_irradiance(m_maps.caustic, {s.p, n, kFixedRadiusK, r, EstimateFilter::cone});
    }
    return estimate_irradiance(m_maps.caustic,
                               {s.p, n, std::size_t(m_settings.caustic_k), m_caustic_radius, EstimateFilter::cone});
}

glm::vec3 Integrator::global_irradiance(const glm::vec3& p, const glm::vec3& normal) const {
    const PhotonMapsData* guide = m_plan.radius_guide;
    if (!guide) return m_maps.lookup_irradiance(p, normal);
    if (!m_maps.has_global()) return glm::vec3(0.0f);
    const float r = guide->global_disc_radius(p, normal) * m_plan.radius_scale;
    return estimate_irradiance(m_maps.global, {p, normal, kFixedRadiusK, r});
}

glm::vec3 Integrator::follow_gather(Ray ray, MediumStack medium, Rng& rng) const {
    const Hit hit = m_scene.bvh->intersect(ray);
    if (!hit.valid()) return glm::vec3(0.0f);
    return follow_gather(ray, hit, make_surface(m_scene, ray, hit), medium, rng);
}

glm::vec3 Integrator::follow_gather(Ray ray, Hit hit, Surface s, MediumStack medium, Rng& rng) const {
    glm::vec3 beta(1.0f);
    for (int bounce = 0; bounce < kGatherCap; ++bounce) {
        beta *= medium.transmittance(hit.t);
        const GltfBsdf bsdf(s, ray.dir, m_bsdf);
        // The photon tracer's roulette over d / s / t (without absorption: it only adds noise here).
        const EventChoice ch = choose_event(bsdf.albedo(), beta, rng.uniform(), false);
        if (ch.event == Event::absorb) return glm::vec3(0.0f);
        if (ch.event == Event::diffuse) {
            // Radiance leaving the gather point: its diffuse albedo / pi times the precomputed irradiance.
            const glm::vec3 e = global_irradiance(s.p, s.ng_facing());
            return beta * ch.weight * (1.0f / kPi) * e;
        }
        const BsdfSample smp = sample_event(bsdf, ch.event, {rng.uniform(), rng.uniform()}, rng.uniform());
        if (!smp.ok) return glm::vec3(0.0f);
        beta *= smp.weight / ch.probability;
        if (m_media && ch.event == Event::transmit) {
            const MediumStack beyond = medium.crossed(s);
            beta *= radiance_scale(medium, beyond);
            medium = beyond;
        }
        const float q = survive(bounce, beta, rng);
        if (!(q > 0.0f)) return glm::vec3(0.0f);
        beta /= q;
        ray = spawn(s, smp.wi);
        hit = m_scene.bvh->intersect(ray);
        if (!hit.valid()) return glm::vec3(0.0f);
        s = make_surface(m_scene, ray, hit);
    }
    return glm::vec3(0.0f);
}

glm::vec3 Integrator::gather_irradiance(const Surface& s, int rays, const MediumStack& medium, Rng& rng,
                                        glm::vec3* direction) const {
    if (direction) *direction = s.ns_facing();
    if (!m_plan[Layer::indirect] || !m_maps.has_global() || rays <= 0) return glm::vec3(0.0f);
    // Irradiance (view-independent, so the world-space record cache can hold it):
    // cosine-distributed rays, E = pi mean(L). The diffuse lobe's albedo at the
    // shading point turns it into radiance.
    const Frame3 frame(s.ns_facing());
    const glm::vec3 ng = s.ng_facing();
    glm::vec3 sum(0.0f), vector(0.0f);
    for (int i = 0; i < rays; ++i) {
        glm::vec2 u(rng.uniform(), rng.uniform());
        u = stratify(i, rays, u);
        glm::vec3 dir = frame.to_world(square_to_cosine_hemisphere(u));
        // Keep it above the geometric surface, where the shading normal tilts away.
        if (glm::dot(dir, ng) <= 0.0f) dir = reflect(dir, ng);
        dir = glm::normalize(dir);
        const glm::vec3 l = follow_gather(spawn(s, dir), medium, rng);
        sum += l;
        // D = int L w dw from cosine samples: L w / cos (held off the horizon,
        // where 1 / cos has no bounded variance), weighed by luminance.
        if (direction) vector += (l.x + l.y + l.z) * dir / std::max(glm::dot(dir, frame.n), 0.03f);
    }
    if (direction && glm::dot(vector, vector) > 0.0f) *direction = glm::normalize(vector);
    return sum * (kPi / float(rays));
}

glm::vec3 Integrator::diffuse_radiance(const Surface& s, const GltfBsdf& bsdf, int depth, const MediumStack& medium,
                                       Rng& rng) const {
    const int rays = depth <= kBranchDepth ? m_settings.gather_rays : std::max(1, m_settings.gather_rays / 4);
    const glm::vec3 e = cached_caustic_irradiance(s) + cached_gather_irradiance(s, rays, medium, rng);
    return bsdf.albedo().d * (1.0f / kPi) * e;
}

glm::vec3 Integrator::specular_radiance(const Surface& s, const GltfBsdf& bsdf, int depth, const glm::vec3& beta,
                                        const MediumStack& medium, Rng& rng, int glossy_samples,
                                        const glm::vec3& glossy_direct) const {
    if (depth >= m_settings.max_specular_depth) return glm::vec3(0.0f);
    const bool has_s = bsdf.has_specular(), has_t = bsdf.has_transmission();
    if (!has_s && !has_t) return glm::vec3(0.0f);

    auto reflected = [&](const glm::vec3& b) {
        if (!bsdf.glossy()) {
            const BsdfSample smp = bsdf.sample_specular({0.5f, 0.5f});
            if (!smp.ok) return glm::vec3(0.0f);
            return smp.weight * radiance(spawn(s, smp.wi), depth + 1, b * smp.weight, {}, medium, rng);
        }
        const int n = glossy_samples;
        const int area = depth == 0 ? m_settings.area_samples : 1;
        glm::vec3 sum = glossy_direct * float(n);
        const RayOrigin origin{0.0f, float(n), float(area), s.p, s.ns_facing()};
        for (int i = 0; i < n; ++i) {
            const BsdfSample smp = bsdf.sample_specular({rng.uniform(), rng.uniform()}, rng.uniform());
            if (!smp.ok) continue;
            RayOrigin o = origin;
            o.bsdf_pdf = smp.pdf;
            o.lobe_roughness = bsdf.roughness();
            sum += smp.weight * radiance(spawn(s, smp.wi), depth + 1, b * smp.weight, o, medium, rng);
        }
        return sum / float(n);
    };
    auto transmitted = [&](const glm::vec3& b) {
        const BsdfSample smp = bsdf.sample_transmission();
        if (!smp.ok) return glm::vec3(0.0f);
        const MediumStack beyond = m_media ? medium.crossed(s) : medium;
        const glm::vec3 w = smp.weight * radiance_scale(medium, beyond);
        return w * radiance(spawn(s, smp.wi), depth + 1, b * w, {}, beyond, rng);
    };

    if (depth < kBranchDepth || !(has_s && has_t)) {
        glm::vec3 l(0.0f);
        if (has_s) l += reflected(beta);
        if (has_t) l += transmitted(beta);
        return l;
    }
    // Deep in a dielectric: follow one branch, chosen by its weight.
    const float ms = max_component(bsdf.albedo().s), mt = max_component(bsdf.albedo().t);
    const float ps = ms / (ms + mt);
    if (rng.uniform() < ps) return reflected(beta / ps) / ps;
    return transmitted(beta / (1.0f - ps)) / (1.0f - ps);
}

glm::vec3 Integrator::radiance(const Ray& ray, int depth, const glm::vec3& beta_in, const RayOrigin& origin,
                               const MediumStack& medium, Rng& rng) const {
    const float q = survive(depth, beta_in, rng);
    if (!(q > 0.0f)) return glm::vec3(0.0f);
    const Hit hit = m_scene.bvh->intersect(ray);
    if (!hit.valid()) // the environment, which nothing reaches from inside an absorbing medium
        return m_plan[Layer::emitted] ? medium.transmittance(INFINITY) * environment_radiance(m_scene, ray.dir) *
                                            escaped_weight(ray, origin) / q
                                      : glm::vec3(0.0f);
    const Surface s = make_surface(m_scene, ray, hit);
    const glm::vec3 tr = medium.transmittance(hit.t);
    const GltfBsdf bsdf(s, ray.dir, m_bsdf);
    const glm::vec3 beta = beta_in * tr / q;
    glm::vec3 l = emitted(s, ray, hit, origin);
    if (m_plan.approximate_glossy && origin.lobe_roughness >= kRoughLobe && bsdf.has_diffuse() && !bsdf.has_transmission() &&
        (bsdf.glossy() || !bsdf.has_specular()) && m_plan[Layer::indirect]) {
        // Seen through a rough glossy lobe: the reflection of this point is blurred
        // over a wide cone, so its radiance is the global map's irradiance times
        // the albedo / pi of its diffuse and glossy lobes, as a final-gather ray
        // takes it (Jensen's approximate evaluation): one lookup instead of
        // shadow rays, two cache blends and a recursion (cornell-plastic, whose
        // walls all carry the default dielectric's roughness-0.5 layer).
        const LobeAlbedo& a = bsdf.albedo();
        l += (a.d + a.s) * (1.0f / kPi) * global_irradiance(s.p, s.ng_facing());
        return tr * l / q;
    }
    if (m_plan.approximate_glossy && depth >= 1 && bsdf.glossy() && bsdf.has_diffuse() &&
        bsdf.roughness() >= kRoughLobe &&
        m_plan[Layer::specular] && m_options.glossy != GlossyStrategy::bsdf) {
        // A rough glossy lobe seen through a sharper one (a wall in the copper
        // sphere): recursing here cost ~90 % of cornell-plastic's frame (a chain
        // of glossy bounces per camera sample down to the roulette depth) for a
        // blurred reflection of a blurred reflection. Its direct light stays exact
        // (next-event estimation, unweighted since nothing samples the lobe here);
        // its indirect light is the cached irradiance (the estimate the diffuse
        // base uses) times the lobe's albedo / pi, exact where the incident field
        // is uniform.
        const Direct direct = direct_light(s, bsdf, 1, 0, medium, rng);
        const int rays = std::max(1, m_settings.gather_rays / 4);
        const glm::vec3 e = cached_caustic_irradiance(s) + cached_gather_irradiance(s, rays, medium, rng);
        const LobeAlbedo& a = bsdf.albedo();
        l += direct.diffuse + direct.glossy + (a.d + a.s) * (1.0f / kPi) * e;
        return tr * l / q;
    }
    const Direct direct = direct_light(s, bsdf, depth == 0 ? m_settings.area_samples : 1, 1, medium, rng);
    if (bsdf.has_diffuse()) l += direct.diffuse + diffuse_radiance(s, bsdf, depth, medium, rng);
    if (m_plan[Layer::specular]) l += specular_radiance(s, bsdf, depth, beta, medium, rng, 1, direct.glossy);
    return tr * l / q;
}

glm::vec3 Integrator::photons_view(const Surface& s, const Hit& hit, const Ray& ray, const MediumStack& medium,
                                   Rng& rng) const {
    return follow_gather(ray, hit, s, medium, rng);
}

MediumStack Integrator::camera_media(const glm::vec3& origin) const {
    if (!m_media) return {};
    // A pinhole camera's rays share one origin: walk once per thread and frame, not per sample.
    struct Memo {
        std::uint64_t integrator = 0;
        glm::vec3 origin{0.0f};
        MediumStack media;
    };
    thread_local Memo memo;
    if (memo.integrator != m_id || memo.origin != origin) memo = {m_id, origin, media_at(m_scene, origin)};
    return memo.media;
}

LayerSample Integrator::sample(const Ray& ray, Rng& rng, ComponentClock& clock) const {
    LayerSample out;
    std::optional<Surface> hit_surface;
    Hit hit;
    MediumStack medium;
    {
        ScopedClock t(clock, ComponentClock::camera);
        medium = camera_media(ray.origin); // a camera inside a glass volume sees through its medium
        hit = m_scene.bvh->intersect_camera(ray); // single-sided back faces culled (back_face_culling.hpp)
        if (!hit.valid()) {
            if (m_plan[Layer::emitted]) // the environment seen by this ray
                out[Layer::emitted] = medium.transmittance(INFINITY) * environment_radiance(m_scene, ray.dir);
            return out;
        }
        hit_surface = make_surface(m_scene, ray, hit);
    }
    const Surface& s = *hit_surface;
    const GltfBsdf bsdf(s, ray.dir, m_bsdf);
    const glm::vec3 tr = medium.transmittance(hit.t); // the camera's own segment
    out[Layer::emitted] = emitted(s, ray, hit, {});
    // Glossy samples at the camera hit: the setting for a lobe that reflects
    // everything, fewer for a dim one (the 4-10 % layer of a dielectric), at least 1.
    const int glossy_samples = std::clamp(
        int(std::ceil(float(m_settings.glossy_samples) * max_component(bsdf.albedo().s))), 1,
        std::max(1, m_settings.glossy_samples));
    Direct direct;
    {
        ScopedClock t(clock, ComponentClock::slot(Layer::direct));
        direct = direct_light(s, bsdf, m_settings.area_samples, glossy_samples, medium, rng);
        out[Layer::direct] = direct.diffuse;
    }
    if (bsdf.has_diffuse()) {
        if (m_plan[Layer::caustic]) {
            ScopedClock t(clock, ComponentClock::slot(Layer::caustic));
            out[Layer::caustic] = bsdf.albedo().d * (1.0f / kPi) * cached_caustic_irradiance(s);
        }
        if (m_plan[Layer::indirect]) {
            ScopedClock t(clock, ComponentClock::slot(Layer::indirect));
            out[Layer::indirect] = bsdf.albedo().d * (1.0f / kPi) *
                           cached_gather_irradiance(s, m_settings.gather_rays, medium, rng);
        }
    }
    if (m_plan[Layer::specular]) {
        ScopedClock t(clock, ComponentClock::slot(Layer::specular));
        out[Layer::specular] =
            specular_radiance(s, bsdf, 0, tr, medium, rng, glossy_samples, direct.glossy);
    }
    if (m_plan[Layer::photons]) {
        ScopedClock t(clock, ComponentClock::slot(Layer::photons));
        Rng view_rng = rng;
        out[Layer::photons] = photons_view(s, hit, ray, medium, view_rng); // follow_gather attenuates the camera segment
    }
    if (!medium.empty())
        for (const Layer l : {Layer::emitted, Layer::direct, Layer::specular, Layer::caustic, Layer::indirect})
            out[l] *= tr;
    return out;
}

} // namespace pm::detail
