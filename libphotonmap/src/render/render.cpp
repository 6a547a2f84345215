#include <photonmap/render.hpp>

#include "camera_rays.hpp"
#include "integrator.hpp"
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

detail::RenderPlan make_plan(const Scene& scene, const PhotonMaps& maps) {
    const Effects& fx = scene.effects();
    const auto& md = maps.data();
    detail::RenderPlan p;
    p.direct = !scene.lights().empty() && fx.light_reaches_scene.enabled;
    p.specular = fx.specular.enabled;
    p.caustic = md.has_caustic();
    p.indirect = md.has_global();
    p.photons = md.has_global();
    p.emitted = fx.emission.enabled;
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

} // namespace

Frame render(const Scene& scene, const PhotonMaps& maps, const Camera& camera, const RenderSettings& settings,
             const RenderOptions& options) {
    validate(settings);
    using Clock = std::chrono::steady_clock;
    const auto t0 = Clock::now();
    const detail::RenderPlan plan = make_plan(scene, maps);
    const detail::Integrator integrator(scene.data(), maps.data(), settings, plan);
    const detail::CameraRays cameras(camera, settings.width, settings.height);
    const int w = settings.width, spp = settings.spp;
    // Pixels keep their whole-frame coordinates (camera ray, sample streams);
    // only where they are written depends on the region.
    const PixelRegion region = checked_region(settings, options);
    const int rw = region.width(), rh = region.height();

    Frame frame;
    frame.width = rw;
    frame.height = rh;
    auto enable = [&](Layer l, bool on) {
        if (on) frame.layers[std::size_t(l)].emplace(rw, rh);
    };
    enable(Layer::combined, true);
    enable(Layer::direct, plan.direct);
    enable(Layer::specular, plan.specular);
    enable(Layer::caustic, plan.caustic);
    enable(Layer::indirect, plan.indirect);
    enable(Layer::emitted, plan.emitted);
    enable(Layer::photons, plan.photons);

    const int tiles_x = (rw + kTile - 1) / kTile, tiles_y = (rh + kTile - 1) / kTile;
    detail::ProgressReporter reporter(options.progress, options.cancel, "render", std::uint64_t(tiles_x) * tiles_y);
    oneapi::tbb::enumerable_thread_specific<detail::ComponentClock> clocks;
    std::atomic<std::uint64_t> non_finite{0};

    detail::run_in_arena(options.threads, [&] {
        oneapi::tbb::parallel_for(0, tiles_x * tiles_y, [&](int tile) {
            reporter.check_cancel();
            detail::enable_flush_to_zero();
            detail::ComponentClock& clock = clocks.local();
            const int tx = region.x0 + (tile % tiles_x) * kTile, ty = region.y0 + (tile / tiles_x) * kTile;
            for (int y = ty; y < std::min(region.y1, ty + kTile); ++y) {
                for (int x = tx; x < std::min(region.x1, tx + kTile); ++x) {
                    const std::uint64_t pixel = std::uint64_t(y) * std::uint64_t(w) + std::uint64_t(x);
                    detail::LayerSample acc;
                    for (int s = 0; s < spp; ++s) {
                        detail::Rng rng(settings.seed, detail::RngDomain::pixels, pixel * std::uint64_t(spp) + s);
                        const float jx = rng.uniform(), jy = rng.uniform();
                        const glm::vec2 j = detail::stratify(s, spp, {jx, jy});
                        const detail::LayerSample ls = integrator.sample(cameras.ray(x + j.x, y + j.y), rng, clock);
                        const glm::vec3 sum = ls.emitted + ls.direct + ls.specular + ls.caustic + ls.indirect;
                        // Last line of defence: a non-finite sample is dropped and counted, never written.
                        if (!finite(sum) || !finite(ls.photons)) {
                            ++non_finite;
                            continue;
                        }
                        acc.emitted += ls.emitted;
                        acc.direct += ls.direct;
                        acc.specular += ls.specular;
                        acc.caustic += ls.caustic;
                        acc.indirect += ls.indirect;
                        acc.photons += ls.photons;
                    }
                    const float inv = 1.0f / float(spp);
                    const std::size_t o =
                        (std::size_t(y - region.y0) * std::size_t(rw) + std::size_t(x - region.x0)) * 3;
                    auto put = [&](Layer l, const glm::vec3& v) {
                        auto& img = frame.layers[std::size_t(l)];
                        if (!img) return;
                        img->rgb[o] = v.x * inv;
                        img->rgb[o + 1] = v.y * inv;
                        img->rgb[o + 2] = v.z * inv;
                    };
                    put(Layer::combined, acc.emitted + acc.direct + acc.specular + acc.caustic + acc.indirect);
                    put(Layer::direct, acc.direct);
                    put(Layer::specular, acc.specular);
                    put(Layer::caustic, acc.caustic);
                    put(Layer::indirect, acc.indirect);
                    put(Layer::emitted, acc.emitted);
                    put(Layer::photons, acc.photons);
                }
            }
            reporter.advance(1);
        });
    });
    reporter.finish();

    // Phase breakdown: wall time split by each component's share of CPU time.
    const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
    detail::ComponentClock total;
    for (const auto& c : clocks)
        for (int i = 0; i < detail::ComponentClock::count; ++i) total.seconds[i] += c.seconds[i];
    double cpu = 0.0;
    for (double s : total.seconds) cpu += s;
    const char* names[] = {"render: camera rays", "render: direct", "render: specular", "render: caustic",
                           "render: indirect", "render: photons view"};
    for (int i = 0; i < detail::ComponentClock::count; ++i)
        if (total.seconds[i] > 0.0) frame.timings.push_back({names[i], cpu > 0.0 ? wall * total.seconds[i] / cpu : 0.0});
    frame.timings.push_back({"render total", wall});
    if (non_finite > 0)
        frame.warnings.push_back(std::to_string(non_finite.load()) + " non-finite samples dropped");
    return frame;
}

} // namespace pm
