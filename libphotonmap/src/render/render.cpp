#include <photonmap/render.hpp>

#include "camera_rays.hpp"
#include "aux_layers.hpp"
#include "integrator.hpp"
#include "lookup_memo.hpp"
#include "../sampling/warps.hpp"
#include "../core/progress_reporter.hpp"
#include "../core/thread_arena.hpp"
#include <photonmap/error.hpp>
#include <photonmap/photon_maps.hpp>
#include <photonmap/scene.hpp>

#include <oneapi/tbb/enumerable_thread_specific.h>
#include <oneapi/tbb/parallel_for.h>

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

    // Samples [first, first + count) of a pixel, stratified among themselves.
    struct PixelSum {
        detail::LayerSample sum;
        int taken = 0;
        int finite = 0; // taken minus the non-finite ones: the divisor
        double mean = 0.0, m2 = 0.0; // Welford over the samples' mean channel
    };
    auto sample_pixel = [&](int x, int y, int first, int count, PixelSum& ps, detail::ComponentClock& clock) {
        const std::uint64_t pixel = std::uint64_t(y) * std::uint64_t(w) + std::uint64_t(x);
        const std::uint32_t pattern = detail::jitter_pattern(settings.seed, pixel, first);
        for (int b = 0; b < count; ++b) {
            const std::uint64_t index = pixel * std::uint64_t(max_spp) + std::uint64_t(first + b);
            detail::Rng rng(settings.seed, detail::RngDomain::pixels, index);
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
    auto in_region = [&](int x, int y) { return x >= region.x0 && x < region.x1 && y >= region.y0 && y < region.y1; };
    auto out_index = [&](int x, int y) {
        return (std::size_t(y - region.y0) * std::size_t(rw) + std::size_t(x - region.x0)) * 3;
    };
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
    auto for_tiles = [&](const PixelRegion& r, auto&& body) {
        const int tiles_x = (r.width() + kTile - 1) / kTile;
        oneapi::tbb::parallel_for(0, tiles_of(r), [&](int tile) {
            reporter.check_cancel();
            detail::enable_flush_to_zero();
            const int x0 = r.x0 + (tile % tiles_x) * kTile, y0 = r.y0 + (tile / tiles_x) * kTile;
            body(x0, y0, std::min(r.x1, x0 + kTile), std::min(r.y1, y0 + kTile));
            reporter.advance(1);
        });
    };
    // Second pass: a pixel whose own samples disagree, or whose 3x3
    // neighbourhood differs from it by more than the target (an edge the
    // first samples may have missed inside the pixel), takes max_spp - spp more.
    const float target = float(settings.adaptive_error);
    auto refine_pixel = [&](int x, int y) {
        const std::size_t i = grown_index(x, y);
        bool refine = pass1_error[i] > target;
        for (int dy = -1; dy <= 1 && !refine; ++dy)
            for (int dx = -1; dx <= 1 && !refine; ++dx) {
                const int nx = x + dx, ny = y + dy;
                if (nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
                refine = std::abs(pass1_mean[grown_index(nx, ny)] - pass1_mean[i]) > 4.0f * target;
            }
        if (!refine) return;
        // Re-read the first pass's sums from the frame (mean x count).
        PixelSum ps;
        ps.taken = spp;
        ps.finite = spp; // the stored mean already is per finite sample
        const std::size_t o = out_index(x, y);
        auto get = [&](Layer l) {
            const auto& img = frame.layers[std::size_t(l)];
            if (!img) return glm::vec3(0.0f);
            return glm::vec3(img->rgb[o], img->rgb[o + 1], img->rgb[o + 2]) * float(spp);
        };
        for (Layer l : kAllLayers)
            if (l != Layer::combined) ps.sum[l] = get(l);
        const detail::LookupMemo::Scope memo; // blends reused among this pixel's new samples
        sample_pixel(x, y, spp, max_spp - spp, ps, clocks.local());
        samples.local() += std::uint64_t(max_spp - spp);
        put_pixel(x, y, ps);
    };
    auto first_pass_pixel = [&](int x, int y) {
        PixelSum ps;
        sample_pixel(x, y, 0, spp, ps, clocks.local());
        if (in_region(x, y)) {
            samples.local() += std::uint64_t(ps.taken);
            put_pixel(x, y, ps);
        }
        if (adaptive) {
            const std::size_t i = grown_index(x, y);
            pass1_mean[i] = float(ps.mean);
            pass1_error[i] = ps.taken > 1 ? float(std::sqrt(ps.m2 / (double(ps.taken - 1) * ps.taken))) : 0.0f;
        }
    };
    static_assert(kTile % kQuad == 0, "a tile of the first pass holds whole quads");
    detail::run_in_arena(options.threads, [&] {
        for_tiles(grown, [&](int x0, int y0, int x1, int y1) {
            for (int qy = y0; qy < y1; qy += kQuad)
                for (int qx = x0; qx < x1; qx += kQuad) {
                    const detail::LookupMemo::Scope memo; // blends reused within this quad
                    for (int y = qy; y < std::min(qy + kQuad, y1); ++y)
                        for (int x = qx; x < std::min(qx + kQuad, x1); ++x) first_pass_pixel(x, y);
                }
        });
        if (!adaptive) return;
        for_tiles(region, [&](int x0, int y0, int x1, int y1) {
            for (int y = y0; y < y1; ++y)
                for (int x = x0; x < x1; ++x) refine_pixel(x, y);
        });
    });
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
