#include "photon_tracer.hpp"

#include "../core/progress_reporter.hpp"
#include "../geometry/ray_offset.hpp"
#include "../scene/light_sampling.hpp"
#include "../scene/make_surface.hpp"
#include "../scene/medium_probe.hpp"
#include "../shading/scatter.hpp"

#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace pm::detail {

namespace {

constexpr std::uint64_t kBlock = 4096; // fixed, so results never depend on scheduling

// `medium`: what the photon starts in; empty (and never changed) when the scene has no absorbing volume.
void trace_one(const SceneData& scene, PhotonPass pass, Ray ray, glm::vec3 power, MediumStack medium,
               int max_depth, const BsdfOptions& options, Rng& rng, std::vector<Photon>& out) {
    const bool media = scene.effects.media.enabled;
    int specular_events = 0;
    for (int depth = 0; depth < max_depth; ++depth) {
        const Hit hit = scene.bvh->intersect(ray);
        if (!hit.valid()) return;
        const Surface surf = make_surface(scene, ray, hit);
        power *= medium.transmittance(hit.t);
        const GltfBsdf bsdf(surf, ray.dir, options);

        // Storage rules: surfaces with a diffuse lobe only; the caustic map only L S+ D.
        // The stored power carries the diffuse lobe's factor for this arrival
        // direction (it depends on nothing else), so every estimate from the
        // maps reads the lobe's reflected radiance as albedo().d / pi E; the
        // photon itself goes on with its flux.
        if (bsdf.has_diffuse()) {
            const bool store = pass == PhotonPass::global || specular_events > 0;
            if (store) out.push_back({surf.p, power * bsdf.diffuse_arrival_factor(), ray.dir, surf.ng_facing()});
        }

        const EventChoice choice = choose_event(bsdf.albedo(), power, rng.uniform());
        if (choice.event == Event::absorb) return;
        if (choice.event == Event::diffuse && pass == PhotonPass::caustic) return; // no longer L S+
        const BsdfSample smp = sample_event(bsdf, choice.event, {rng.uniform(), rng.uniform()}, rng.uniform());
        if (!smp.ok) return;
        if (choice.event != Event::diffuse) ++specular_events;
        if (media && choice.event == Event::transmit) medium = medium.crossed(surf);
        power *= smp.weight / choice.probability;
        if (!(max_component(power) > 0.0f) || !std::isfinite(power.x + power.y + power.z)) return;
        ray = Ray{spawn_origin(surf.p, surf.ng, smp.wi), smp.wi};
    }
}

} // namespace

std::vector<std::uint64_t> allocate_photons(const std::vector<Light>& lights, std::uint64_t total) {
    std::vector<double> weight(lights.size());
    for (std::size_t i = 0; i < lights.size(); ++i) {
        const glm::vec3& p = lights[i].power;
        weight[i] = std::max(0.0, double(p.x) + double(p.y) + double(p.z));
    }
    const double sum = std::accumulate(weight.begin(), weight.end(), 0.0);
    std::vector<std::uint64_t> count(lights.size(), 0);
    if (!(sum > 0.0) || total == 0) return count;
    std::vector<std::pair<double, std::size_t>> remainders;
    std::uint64_t given = 0;
    for (std::size_t i = 0; i < lights.size(); ++i) {
        const double exact = double(total) * weight[i] / sum;
        count[i] = std::uint64_t(std::floor(exact));
        given += count[i];
        if (weight[i] > 0.0) remainders.push_back({exact - double(count[i]), i});
    }
    std::stable_sort(remainders.begin(), remainders.end(), [](auto& a, auto& b) { return a.first > b.first; });
    for (std::size_t r = 0; given < total && !remainders.empty(); r = (r + 1) % remainders.size(), ++given)
        ++count[remainders[r].second];
    return count;
}

std::vector<Photon> trace_photons(const SceneData& scene, PhotonPass pass, std::uint64_t emitted, int max_depth,
                                  const BsdfOptions& options, std::uint64_t seed, const ProgressCallback& progress, const CancelToken* cancel,
                                  TraceStats* stats, std::optional<RngDomain> domain_override) {
    const std::vector<std::uint64_t> per_light = allocate_photons(scene.lights, emitted);
    std::vector<std::uint64_t> first(per_light.size() + 1, 0);
    for (std::size_t i = 0; i < per_light.size(); ++i) first[i + 1] = first[i] + per_light[i];
    const std::uint64_t total = first.back();
    if (stats) {
        stats->emitted = total;
        stats->emitted_power = glm::dvec3(0.0);
        for (std::size_t i = 0; i < per_light.size(); ++i)
            if (per_light[i] > 0) stats->emitted_power += glm::dvec3(scene.lights[i].power);
    }
    const std::uint64_t blocks = (total + kBlock - 1) / kBlock;
    std::vector<std::vector<Photon>> results(blocks);
    ProgressReporter reporter(progress, cancel,
                              pass == PhotonPass::global ? "global photons" : "caustic photons", total);
    const RngDomain domain = domain_override ? *domain_override
                             : pass == PhotonPass::global ? RngDomain::global_photons
                                                          : RngDomain::caustic_photons;
    std::vector<MediumStack> start_media(scene.lights.size());
    if (scene.effects.media.enabled)
        for (std::size_t i = 0; i < scene.lights.size(); ++i) start_media[i] = light_media(scene, i);

    oneapi::tbb::parallel_for(std::uint64_t(0), blocks, [&](std::uint64_t b) {
        reporter.check_cancel();
        enable_flush_to_zero();
        const std::uint64_t begin = b * kBlock, end = std::min(total, begin + kBlock);
        std::vector<Photon>& out = results[b];
        std::size_t light = std::size_t(std::upper_bound(first.begin(), first.end(), begin) - first.begin()) - 1;
        for (std::uint64_t i = begin; i < end; ++i) {
            while (i >= first[light + 1]) ++light;
            Rng rng(seed, domain, i);
            const EmittedRay e = sample_emission(scene, light, rng);
            const glm::vec3 power = scene.lights[light].power * e.power_scale / float(per_light[light]);
            trace_one(scene, pass, Ray{e.origin, e.dir}, power, start_media[light], max_depth, options, rng, out);
        }
        reporter.advance(end - begin);
    });
    reporter.finish();

    std::size_t count = 0;
    for (const auto& r : results) count += r.size();
    std::vector<Photon> photons;
    photons.reserve(count);
    // Each block is freed once copied, so the traced photons are held about
    // once, not twice, at the build's peak.
    for (auto& r : results) {
        photons.insert(photons.end(), r.begin(), r.end());
        std::vector<Photon>().swap(r);
    }
    return photons;
}

} // namespace pm::detail
