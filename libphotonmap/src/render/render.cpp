#include <photonmap/render.hpp>

#include "camera_rays.hpp"
#include "aux_layers.hpp"
#include "integrator.hpp"
#include "error_estimate.hpp"
#include "lookup_memo.hpp"
#include "neighbour_edge.hpp"
#include "../sampling/warps.hpp"
#include "../core/progress_reporter.hpp"
#include "../core/thread_arena.hpp"
#include <photonmap/error.hpp>
#include <photonmap/photon_maps.hpp>
#include <photonmap/scene.hpp>

#include <oneapi/tbb/enumerable_thread_specific.h>
#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>

namespace pm {


namespace {

constexpr int kTile = 16;
constexpr int kQuad = 2; // pixels a side of the first pass's blocks of shared record blends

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

bool finite(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

glm::vec3 combined(const detail::LayerSample& ls) {
    glm::vec3 sum(0.0f);
    for (const LayerInfo& l : kLayers)
        if (l.in_combined) sum += ls[l.id];
    return sum;
}

bool all_finite(const detail::LayerSample& ls) {
    for (const glm::vec3& v : ls.value)
        if (!finite(v)) return false;
    return true;
}

} // namespace

Frame render(const Scene& scene, const PhotonMaps& maps, const Camera& camera, const RenderSettings& settings,
             const RenderOptions& options) {
    validate(settings);
    using Clock = std::chrono::steady_clock;
    const auto t0 = Clock::now();
    const detail::RenderPlan plan = make_plan(scene, maps, options);
    const detail::Integrator integrator(scene.data(), maps.data(), settings, plan);
    const detail::CameraRays cameras(camera, settings.width, settings.height);
    const int w = settings.width, h = settings.height, spp = settings.spp;
    const int max_spp = std::max(spp, settings.max_spp);
    // Pixels keep their whole-frame coordinates (camera ray, sample streams);
    // only where they are written depends on the region.
    const PixelRegion region = checked_region(settings, options);
    if (options.refine_mask &&
        options.refine_mask->size() != std::size_t(region.width()) * std::size_t(region.height()))
        throw SettingsError("refine_mask", "refine_mask: " + std::to_string(options.refine_mask->size()) +
                                               " flags for a region of " +
                                               std::to_string(std::size_t(region.width()) * region.height()) +
                                               " pixels");
    const int rw = region.width(), rh = region.height();

    Frame frame;
    frame.width = rw;
    frame.height = rh;
    frame.camera = camera;
    frame.settings = settings;
    for (Layer l : kAllLayers)
        if (plan[l]) frame.layers[std::size_t(l)].emplace(rw, rh);

    // Adaptive sampling runs a second pass over the pixels the first flagged;
    // its decision reads the first pass one pixel around each pixel, so the
    // first pass covers the region grown by one pixel (within the frame).
    // The first pass also shares record blends among the samples of a 2x2
    // quad of pixels at even whole-frame coordinates (LookupMemo), so it
    // covers every quad it touches whole: a region stays bit-identical to
    // those pixels of the whole frame.
    const bool adaptive = max_spp > spp;
    PixelRegion grown = adaptive ? PixelRegion{std::max(0, region.x0 - 1), std::max(0, region.y0 - 1),
                                               std::min(w, region.x1 + 1), std::min(h, region.y1 + 1)}
                                 : region;
    grown = {grown.x0 - grown.x0 % kQuad, grown.y0 - grown.y0 % kQuad,
             std::min(w, grown.x1 + (kQuad - grown.x1 % kQuad) % kQuad),
             std::min(h, grown.y1 + (kQuad - grown.y1 % kQuad) % kQuad)};
    const int gw = grown.width(), gh = grown.height();
    const auto tiles_of = [](const PixelRegion& r) {
        return ((r.width() + kTile - 1) / kTile) * ((r.height() + kTile - 1) / kTile);
    };
    detail::ProgressReporter reporter(options.progress, options.cancel, "render",
                                      std::uint64_t(tiles_of(grown)) + (adaptive ? std::uint64_t(tiles_of(region)) : 0));
    oneapi::tbb::enumerable_thread_specific<detail::ComponentClock> clocks;
    std::atomic<std::uint64_t> non_finite{0};
    oneapi::tbb::enumerable_thread_specific<std::uint64_t> samples;

    // Samples [first, first + count) of a pixel, stratified among themselves;
    // sample b draws from stream base + b of `domain`.
    struct PixelSum {
        detail::LayerSample sum;
        int taken = 0;
        int finite = 0; // taken minus the non-finite ones: the divisor
        double mean = 0.0, m2 = 0.0; // Welford over the samples' mean channel (adaptive decision)
    };
    auto sample_stream = [&](int x, int y, int first, int count, detail::RngDomain domain, std::uint64_t base,
                             PixelSum& ps, detail::ComponentClock& clock) {
        const std::uint64_t pixel = std::uint64_t(y) * std::uint64_t(w) + std::uint64_t(x);
        const std::uint32_t pattern = detail::jitter_pattern(settings.seed, pixel, first);
        for (int b = 0; b < count; ++b) {
            const std::uint64_t index = base + std::uint64_t(b);
            detail::Rng rng(settings.seed, domain, index);
            const glm::vec2 j = detail::pixel_jitter(rng, b, count, pattern);
            clock.active = index % detail::ComponentClock::kClockEvery == 0; // sampled timers
            const detail::LayerSample ls = integrator.sample(cameras.ray(x + j.x, y + j.y), rng, clock);
            ++ps.taken;
            const glm::vec3 sum = combined(ls);
            // Last line of defence: a non-finite sample is dropped and counted, never
            // written; the pixel is the mean of its finite samples.
            if (!finite(sum) || !all_finite(ls)) {
                ++non_finite;
                continue;
            }
            ++ps.finite;
            for (std::size_t l = 0; l < kLayerCount; ++l) ps.sum.value[l] += ls.value[l];
            const double v = (double(sum.x) + sum.y + sum.z) / 3.0, d = v - ps.mean;
            ps.mean += d / double(ps.taken);
            ps.m2 += d * (v - ps.mean);
        }
    };
    auto sample_pixel = [&](int x, int y, int first, int count, PixelSum& ps, detail::ComponentClock& clock) {
        const std::uint64_t pixel = std::uint64_t(y) * std::uint64_t(w) + std::uint64_t(x);
        sample_stream(x, y, first, count, detail::RngDomain::pixels, pixel * std::uint64_t(max_spp) + std::uint64_t(first),
                      ps, clock);
    };
    auto in_region = [&](int x, int y) { return x >= region.x0 && x < region.x1 && y >= region.y0 && y < region.y1; };
    auto out_pixel = [&](int x, int y) { return std::size_t(y - region.y0) * std::size_t(rw) + std::size_t(x - region.x0); };
    auto out_index = [&](int x, int y) { return out_pixel(x, y) * 3; };
    auto put_pixel = [&](int x, int y, const PixelSum& ps) {
        const float inv = ps.finite > 0 ? 1.0f / float(ps.finite) : 0.0f;
        const std::size_t o = out_index(x, y);
        auto put = [&](Layer l, const glm::vec3& v) {
            auto& img = frame.layers[std::size_t(l)];
            if (!img) return;
            img->rgb[o] = v.x * inv;
            img->rgb[o + 1] = v.y * inv;
            img->rgb[o + 2] = v.z * inv;
        };
        for (Layer l : kAllLayers) put(l, l == Layer::combined ? combined(ps.sum) : ps.sum[l]);
    };
    // Each region pixel's finite samples so far (the divisor later passes
    // extend) and whether the adaptive pass refined it (which a probe of the
    // error estimate repeats).
    struct PixelCount {
        int finite = 0;
        bool refined = false;
        int rounds = 0; // a stopping rule's rounds this pixel took
    };
    std::vector<PixelCount> counts(std::size_t(rw) * rh);
    // A pixel's sums so far, read back from the frame (mean x finite count),
    // to which more samples are added.
    auto resume_pixel = [&](int x, int y, PixelSum& ps) {
        const int n = counts[out_pixel(x, y)].finite;
        ps.taken = ps.finite = n;
        const std::size_t o = out_index(x, y);
        for (Layer l : kAllLayers) {
            const auto& img = frame.layers[std::size_t(l)];
            if (l != Layer::combined && img)
                ps.sum[l] = glm::vec3(img->rgb[o], img->rgb[o + 1], img->rgb[o + 2]) * float(n);
        }
    };
    // First pass: spp samples everywhere; the mean and its standard error
    // are kept for the second pass's decision (a function of the first pass
    // only, so the image does not depend on scheduling).
    std::vector<float> pass1_mean, pass1_error;
    if (adaptive) {
        pass1_mean.resize(std::size_t(gw) * gh);
        pass1_error.resize(std::size_t(gw) * gh);
    }
    auto grown_index = [&](int x, int y) { return std::size_t(y - grown.y0) * std::size_t(gw) + std::size_t(x - grown.x0); };
    // body(x0, y0, x1, y1) on each kTile-square tile of `r`, in parallel.
    // Passes past the planned two (the error estimate, a stopping rule's
    // rounds) check for cancellation without counting as progress.
    auto for_tiles = [&](const PixelRegion& r, auto&& body, bool progress = true) {
        const int tiles_x = (r.width() + kTile - 1) / kTile;
        oneapi::tbb::parallel_for(0, tiles_of(r), [&](int tile) {
            reporter.check_cancel();
            detail::enable_flush_to_zero();
            const int x0 = r.x0 + (tile % tiles_x) * kTile, y0 = r.y0 + (tile / tiles_x) * kTile;
            body(tile, x0, y0, std::min(r.x1, x0 + kTile), std::min(r.y1, y0 + kTile));
            if (progress) reporter.advance(1);
        });
    };
    // Second pass: a pixel whose own samples disagree, or whose 3x3
    // neighbourhood differs from it by more than the target (an edge the
    // first samples may have missed inside the pixel), takes max_spp - spp more.
    const float target = float(settings.adaptive_error);
    auto refine_pixel = [&](int x, int y) {
        const std::size_t i = grown_index(x, y);
        const bool given = options.refine_mask != nullptr;
        const bool refine =
            given ? (*options.refine_mask)[out_pixel(x, y)] != 0
                  : pass1_error[i] > target || detail::differs_from_neighbours(x, y, w, h, target, [&](int nx, int ny) {
                        return pass1_mean[grown_index(nx, ny)];
                    });
        if (!refine) return;
        PixelSum ps;
        resume_pixel(x, y, ps);
        const detail::LookupMemo::Scope memo; // blends reused among this pixel's new samples
        sample_pixel(x, y, spp, max_spp - spp, ps, clocks.local());
        samples.local() += std::uint64_t(max_spp - spp);
        put_pixel(x, y, ps);
        counts[out_pixel(x, y)] = {ps.finite, true};
    };
    auto first_pass_pixel = [&](int x, int y) {
        PixelSum ps;
        sample_pixel(x, y, 0, spp, ps, clocks.local());
        if (in_region(x, y)) {
            samples.local() += std::uint64_t(ps.taken);
            put_pixel(x, y, ps);
            counts[out_pixel(x, y)].finite = ps.finite;
        }
        if (adaptive) {
            const std::size_t i = grown_index(x, y);
            pass1_mean[i] = float(ps.mean);
            pass1_error[i] = ps.taken > 1 ? float(std::sqrt(ps.m2 / (double(ps.taken - 1) * ps.taken))) : 0.0f;
        }
    };
    // A round of a stopping rule: spp more samples in a pixel, from streams
    // of their own (the pixel's round k, pixel, sample), so a pixel depends
    // only on how many rounds it took.
    const int round_spp = std::max(1, spp);
    // A pixel's k-th round doubles its samples (at least spp, at most 64 a
    // round), so a few rounds reach a noisy pixel's need.
    auto round_count = [&](int k) { return std::min(64, std::max(round_spp, (max_spp > spp ? max_spp : spp) << k)); };
    auto round_first = [&](int k) {
        int first = max_spp;
        for (int i = 0; i < k; ++i) first += round_count(i);
        return first;
    };
    auto round_pixel = [&](int x, int y) {
        PixelSum ps;
        resume_pixel(x, y, ps);
        PixelCount& pc = counts[out_pixel(x, y)];
        const std::uint64_t pixel = std::uint64_t(y) * std::uint64_t(w) + std::uint64_t(x);
        const int first = round_first(pc.rounds), count = round_count(pc.rounds);
        const std::uint64_t base = pixel * (std::uint64_t(1) << 20) + std::uint64_t(first);
        const detail::LookupMemo::Scope memo;
        sample_stream(x, y, first, count, detail::RngDomain::sample_rounds, base, ps, clocks.local());
        samples.local() += std::uint64_t(count);
        put_pixel(x, y, ps);
        pc.finite = ps.finite;
        ++pc.rounds;
    };
    // Each pixel's largest difference to its four neighbours in the frame so
    // far (mean channel), and its RMS over the region: where the variance
    // lives (edges, highlights, fireflies), for the probes and the rounds.
    auto neighbour_difference = [&](std::vector<float>& diff) {
        const auto& img = *frame.layers[std::size_t(Layer::combined)];
        auto lum = [&](int x, int y) {
            const std::size_t o = out_index(x, y);
            return (double(img.rgb[o]) + img.rgb[o + 1] + img.rgb[o + 2]) / 3.0;
        };
        diff.assign(std::size_t(rw) * rh, 0.0f);
        double sum2 = 0.0;
        for (int y = region.y0; y < region.y1; ++y)
            for (int x = region.x0; x < region.x1; ++x) {
                const double v = lum(x, y);
                double d = 0.0;
                if (x > region.x0) d = std::max(d, std::abs(v - lum(x - 1, y)));
                if (x + 1 < region.x1) d = std::max(d, std::abs(v - lum(x + 1, y)));
                if (y > region.y0) d = std::max(d, std::abs(v - lum(x, y - 1)));
                if (y + 1 < region.y1) d = std::max(d, std::abs(v - lum(x, y + 1)));
                if (!std::isfinite(d)) d = 0.0;
                diff[out_pixel(x, y)] = float(d);
                sum2 += d * d;
            }
        return std::sqrt(sum2 / std::max(1.0, double(rw) * double(rh)));
    };
    // The noise term of the error estimate: at probe pixels
    // (error_estimate.hpp) a second, independent estimate with the same
    // structure as the pixel's own (its first pass, its adaptive batch if
    // it was refined, the rounds) is taken from streams of its own. The two
    // are independent draws of one estimator, so half their squared
    // difference estimates the variance of the pixel's value,
    // stratification included (which the spread of a pixel's samples would
    // overstate); each probe counts with the inverse of its probability.
    struct Probe {
        int x = 0, y = 0;
        double weight = 1.0; // 1 / the probability it was probed with
        PixelSum b{};        // the second estimate's sums
        int batches = 0;     // sample batches replicated so far
        double d2 = 0.0;     // mean over channels of (pixel - second estimate)^2
        bool valid = false;
    };
    std::vector<Probe> probes;
    auto pick_probes = [&] {
        std::vector<float> diff;
        const double d_rms = neighbour_difference(diff);
        // A small region is probed whole (its estimate would rest on a handful of pixels).
        const bool all = double(rw) * double(rh) < 64.0 * detail::kProbeEvery;
        for (int y = region.y0; y < region.y1; ++y)
            for (int x = region.x0; x < region.x1; ++x) {
                const std::uint64_t pixel = std::uint64_t(y) * std::uint64_t(w) + std::uint64_t(x);
                const double p = all ? 1.0 : detail::probe_probability(diff[out_pixel(x, y)], d_rms);
                if (detail::probe_draw(settings.seed, pixel) < p) probes.push_back({x, y, 1.0 / p});
            }
    };
    // The probe's batches follow the pixel's: 0 the first pass, 1 the
    // adaptive batch (refined pixels), then one per round.
    auto probe_batch = [&](Probe& pr, int batch, detail::ComponentClock& clock) {
        const std::uint64_t pixel = std::uint64_t(pr.y) * std::uint64_t(w) + std::uint64_t(pr.x);
        const std::uint64_t base = pixel << 24;
        int first = 0, count = spp;
        if (batch == 1) first = spp, count = max_spp - spp;
        else if (batch >= 2) first = round_first(batch - 2), count = round_count(batch - 2);
        const detail::LookupMemo::Scope memo;
        sample_stream(pr.x, pr.y, (1 << 20) + first, count, detail::RngDomain::error_probes, base + std::uint64_t(first),
                      pr.b, clock);
    };
    auto update_probe = [&](Probe& pr) {
        detail::ComponentClock& clock = clocks.local();
        const PixelCount& pc = counts[out_pixel(pr.x, pr.y)];
        if (pr.batches == 0) {
            probe_batch(pr, 0, clock);
            if (pc.refined) probe_batch(pr, 1, clock);
            pr.batches = 2;
        }
        for (; pr.batches < 2 + pc.rounds; ++pr.batches) probe_batch(pr, pr.batches, clock);
        pr.valid = pc.finite > 0 && pr.b.finite > 0;
        if (!pr.valid) return;
        const std::size_t o = out_index(pr.x, pr.y);
        const auto& img = *frame.layers[std::size_t(Layer::combined)];
        const glm::vec3 bm = combined(pr.b.sum) / float(pr.b.finite);
        const glm::dvec3 d = glm::dvec3(img.rgb[o], img.rgb[o + 1], img.rgb[o + 2]) - glm::dvec3(bm);
        pr.d2 = (d.x * d.x + d.y * d.y + d.z * d.z) / 3.0;
    };
    auto estimate_noise = [&]() {
        oneapi::tbb::parallel_for(std::size_t(0), probes.size(), [&](std::size_t i) {
            reporter.check_cancel();
            detail::enable_flush_to_zero();
            update_probe(probes[i]);
        });
        double sum = 0.0, weights = 0.0; // in probe order: the same whatever the thread count
        std::uint64_t n = 0;
        for (const Probe& pr : probes)
            if (pr.valid) sum += pr.weight * pr.d2, weights += pr.weight, ++n;
        frame.error.probe_pixels = n;
        return weights > 0.0 ? std::sqrt(0.5 * sum / weights) : 0.0;
    };
    static_assert(kTile % kQuad == 0, "a tile of the first pass holds whole quads");
    detail::run_in_arena(options.threads, [&] {
        for_tiles(grown, [&](int, int x0, int y0, int x1, int y1) {
            for (int qy = y0; qy < y1; qy += kQuad)
                for (int qx = x0; qx < x1; qx += kQuad) {
                    const detail::LookupMemo::Scope memo; // blends reused within this quad
                    for (int y = qy; y < std::min(qy + kQuad, y1); ++y)
                        for (int x = qx; x < std::min(qx + kQuad, x1); ++x) first_pass_pixel(x, y);
                }
        });
        if (!adaptive) return;
        for_tiles(region, [&](int, int x0, int y0, int x1, int y1) {
            for (int y = y0; y < y1; ++y)
                for (int x = x0; x < x1; ++x) refine_pixel(x, y);
        });
    });
    const double photon_map_error = detail::photon_map_error(frame, maps.data(), options.record_caches);
    auto assess = [&] {
        const auto tn = Clock::now();
        detail::run_in_arena(options.threads, [&] { frame.error.noise = estimate_noise(); });
        frame.error.photon_map = photon_map_error;
        frame.error.rmse = std::hypot(frame.error.noise, frame.error.photon_map);
        return std::chrono::duration<double>(Clock::now() - tn).count();
    };
    const bool rules = options.target_error > 0.0 || options.time_budget > 0.0;
    double error_seconds = 0.0;
    if (options.error_estimate || rules) {
        pick_probes();
        error_seconds = assess();
    }
    if (rules) {
        double last_round = std::chrono::duration<double>(Clock::now() - t0).count() * double(round_spp) /
                            std::max(1.0, double(std::max(spp, 1)));
        while (true) {
            const double elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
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
            if (options.time_budget > 0.0 && elapsed + last_round > options.time_budget) {
                frame.stopped_by = StopRule::time_budget;
                break;
            }
            const auto tr = Clock::now();
            ++frame.rounds;
            // A round samples the tenth of the pixels whose difference to their
            // neighbours, squared over their samples (a proxy of the variance
            // of their mean), is largest: a function of the frame so far, so
            // the same rounds pick the same pixels whatever the thread count.
            std::vector<float> diff;
            neighbour_difference(diff);
            for (int y = region.y0; y < region.y1; ++y)
                for (int x = region.x0; x < region.x1; ++x) {
                    float& d = diff[out_pixel(x, y)];
                    d = d * d / float(std::max(1, counts[out_pixel(x, y)].finite));
                }
            std::vector<float> sorted = diff;
            auto q = sorted.begin() + std::ptrdiff_t(sorted.size() * 9 / 10);
            std::nth_element(sorted.begin(), q, sorted.end());
            const float threshold = *q;
            const bool everywhere = !(threshold > 0.0f);
            detail::run_in_arena(options.threads, [&] {
                for_tiles(region, [&](int, int x0, int y0, int x1, int y1) {
                    for (int y = y0; y < y1; ++y)
                        for (int x = x0; x < x1; ++x)
                            if (everywhere || diff[out_pixel(x, y)] >= threshold) round_pixel(x, y);
                }, false);
            });
            error_seconds += assess();
            // The next round doubles its pixels' samples: predicted at twice this one.
            last_round = 2.0 * std::chrono::duration<double>(Clock::now() - tr).count();
        }
    }
    reporter.finish();

    // Phase breakdown: wall time split by each component's share of CPU time.
    const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
    detail::ComponentClock total;
    for (const auto& c : clocks)
        for (std::size_t i = 0; i < detail::ComponentClock::count; ++i) total.seconds[i] += c.seconds[i];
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
    std::uint64_t taken = 0;
    for (std::uint64_t n : samples) taken += n;
    frame.mean_spp = double(taken) / (double(rw) * double(rh));
    if (options.aux_layers) {
        const auto ta = Clock::now();
        frame.aux = detail::render_aux_layers(scene.data(), camera, settings, region, options);
        frame.timings.push_back({"render: aux layers", std::chrono::duration<double>(Clock::now() - ta).count()});
    }
    frame.non_finite_samples = non_finite.load();
    if (non_finite > 0)
        frame.warnings.push_back(std::to_string(non_finite.load()) +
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
