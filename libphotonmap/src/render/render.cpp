#include <photonmap/render.hpp>

#include "aux_layers.hpp"
#include "error_estimate.hpp"
#include "frame_sampler.hpp"
#include "integrator.hpp"
#include "noise_probes.hpp"
#include <photonmap/error.hpp>
#include <photonmap/photon_maps.hpp>
#include <photonmap/scene.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>

namespace pm {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

detail::RenderPlan make_plan(const Scene& scene, const PhotonMaps& maps, const RenderOptions& options) {
    const Effects& fx = scene.effects();
    const auto& md = maps.data();
    auto has = [&](LayerSource source) {
        switch (source) {
        case LayerSource::always: return true;
        case LayerSource::lights: return !scene.lights().empty() && fx.light_reaches_scene.enabled;
        case LayerSource::specular: return fx.specular.enabled;
        case LayerSource::caustic_map: return md.has_caustic();
        case LayerSource::global_map: return md.has_global();
        case LayerSource::emission: return fx.emission.enabled || fx.environment.enabled; // an environment is seen where rays escape
        }
        return false;
    };
    detail::RenderPlan p;
    for (const LayerInfo& l : kLayers) p.plan(l.id, has(l.source) && (!l.on_request || options.photons_view));
    p.record_caches = options.record_caches;
    p.approximate_glossy = options.approximate_glossy;
    if (options.radius_guide && options.radius_guide->maps) {
        p.radius_guide = &options.radius_guide->maps->data();
        p.radius_scale = float(options.radius_guide->scale);
    }
    return p;
}

PixelRegion checked_region(const RenderSettings& settings, const RenderOptions& options) {
    if (!options.region) return {0, 0, settings.width, settings.height};
    const PixelRegion r = *options.region;
    if (r.x0 < 0 || r.y0 < 0 || r.x1 > settings.width || r.y1 > settings.height || r.x0 >= r.x1 || r.y0 >= r.y1)
        throw SettingsError("region: " + std::to_string(r.x0) + "," + std::to_string(r.y0) + "," +
                            std::to_string(r.x1) + "," + std::to_string(r.y1) +
                            " is not a non-empty rectangle inside the " + std::to_string(settings.width) + "x" +
                            std::to_string(settings.height) + " frame");
    return r;
}

// A stopping rule's rounds, each followed by `assess` (which refreshes
// frame.error and returns its seconds), until the frame meets the rule;
// returns the seconds the assessments took.
template <class Assess>
double run_rounds(detail::FrameSampler& sampler, const RenderOptions& options, Frame& frame, Clock::time_point t0,
                  const Assess& assess) {
    double error_seconds = 0.0;
    // The first round is predicted to cost what the frame has so far.
    double next_round = seconds_since(t0);
    while (true) {
        if (options.target_error > 0.0 && frame.error.rmse <= options.target_error) {
            frame.stopped_by = StopRule::target_error;
            break;
        }
        if (options.target_error > 0.0 && frame.error.photon_map >= options.target_error) {
            frame.stopped_by = StopRule::error_floor;
            break;
        }
        if (frame.rounds >= std::max(1, options.max_rounds)) {
            frame.stopped_by = StopRule::round_limit;
            break;
        }
        if (options.time_budget > 0.0 && seconds_since(t0) + next_round > options.time_budget) {
            frame.stopped_by = StopRule::time_budget;
            break;
        }
        const auto tr = Clock::now();
        ++frame.rounds;
        sampler.round();
        error_seconds += assess();
        // The next round doubles its pixels' samples: predicted at twice this one.
        next_round = 2.0 * seconds_since(tr);
    }
    return error_seconds;
}

// Wall time split by each component's share of the sampled CPU time.
void add_phase_timings(Frame& frame, const detail::ComponentClock& total, double wall, double error_seconds) {
    double cpu = 0.0;
    for (double s : total.seconds) cpu += s;
    auto share = [&](std::size_t slot) { return cpu > 0.0 ? wall * total.seconds[slot] / cpu : 0.0; };
    if (total.seconds[detail::ComponentClock::camera] > 0.0)
        frame.timings.push_back({"render: camera rays", share(detail::ComponentClock::camera)});
    for (const LayerInfo& l : kLayers) {
        const std::size_t slot = detail::ComponentClock::slot(l.id);
        if (!l.timing.empty() && total.seconds[slot] > 0.0)
            frame.timings.push_back({"render: " + std::string(l.timing), share(slot)});
    }
    frame.timings.push_back({"render: error estimate", error_seconds});
    frame.timings.push_back({"render total", wall});
}

} // namespace

Frame render(const Scene& scene, const PhotonMaps& maps, const Camera& camera, const RenderSettings& settings,
             const RenderOptions& options) {
    validate(settings);
    const auto t0 = Clock::now();
    const detail::RenderPlan plan = make_plan(scene, maps, options);
    const detail::Integrator integrator(scene.data(), maps.data(), settings, plan);
    const PixelRegion region = checked_region(settings, options);
    const std::size_t region_pixels = std::size_t(region.width()) * std::size_t(region.height());
    if (options.refine_mask && options.refine_mask->size() != region_pixels)
        throw SettingsError("refine_mask", "refine_mask: " + std::to_string(options.refine_mask->size()) +
                                               " flags for a region of " + std::to_string(region_pixels) + " pixels");

    Frame frame;
    frame.width = region.width();
    frame.height = region.height();
    frame.camera = camera;
    frame.settings = settings;
    for (Layer l : kAllLayers)
        if (plan[l]) frame.layers[std::size_t(l)].emplace(frame.width, frame.height);

    detail::FrameSampler sampler(integrator, camera, settings, options, region, frame);
    sampler.first_pass();
    sampler.adaptive_pass();

    const bool rules = options.target_error > 0.0 || options.time_budget > 0.0;
    double error_seconds = 0.0;
    if (options.error_estimate || rules) {
        const double photon_map_error = detail::photon_map_error(frame, maps.data(), options.record_caches);
        detail::NoiseProbes probes(sampler);
        auto assess = [&] {
            const auto ta = Clock::now();
            const detail::NoiseProbes::Estimate noise = probes.estimate();
            frame.error.noise = noise.noise;
            frame.error.probe_pixels = noise.pixels;
            frame.error.photon_map = photon_map_error;
            frame.error.rmse = std::hypot(frame.error.noise, frame.error.photon_map);
            return seconds_since(ta);
        };
        error_seconds = assess();
        if (rules) error_seconds += run_rounds(sampler, options, frame, t0, assess);
    }
    sampler.reporter().finish();

    add_phase_timings(frame, sampler.clock_totals(), seconds_since(t0), error_seconds);
    frame.mean_spp = double(sampler.samples_taken()) / double(region_pixels);
    if (options.aux_layers) {
        const auto ta = Clock::now();
        frame.aux = detail::render_aux_layers(scene.data(), camera, settings, region, options);
        frame.timings.push_back({"render: aux layers", seconds_since(ta)});
    }
    frame.non_finite_samples = sampler.non_finite_samples();
    if (frame.non_finite_samples > 0)
        frame.warnings.push_back(std::to_string(frame.non_finite_samples) +
                                 " non-finite samples dropped (each pixel averages its finite samples)");
    return frame;
}

std::vector<Layer> planned_layers(const Scene& scene, const PhotonMaps& maps, const RenderOptions& options) {
    const detail::RenderPlan plan = make_plan(scene, maps, options);
    std::vector<Layer> out;
    for (Layer l : kAllLayers)
        if (plan[l]) out.push_back(l);
    return out;
}

} // namespace pm
