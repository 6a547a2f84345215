#include "photon_maps_data.hpp"

#include "photon_tracer.hpp"
#include "radiance_estimate.hpp"
#include "../cache/map_caches.hpp"
#include "../core/progress_reporter.hpp"
#include "../core/thread_arena.hpp"
#include "../scene/scene_data.hpp"
#include <photonmap/error.hpp>

#include <oneapi/tbb/parallel_for.h>
#include <glm/geometric.hpp>

#include <chrono>

namespace pm {

namespace detail {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Decides one map from the analysis and the setting's toggle; says why.
bool decide(Toggle toggle, const EffectDecision& effect, std::string& reason) {
    switch (toggle) {
    case Toggle::on: reason = "forced on by settings"; return true;
    case Toggle::off: reason = "forced off by settings"; return false;
    case Toggle::automatic: reason = effect.reason; return effect.enabled;
    }
    return false;
}

std::vector<glm::vec3> positions_of(const std::vector<Photon>& photons) {
    std::vector<glm::vec3> p(photons.size());
    for (std::size_t i = 0; i < photons.size(); ++i) p[i] = photons[i].position;
    return p;
}

} // namespace

glm::vec3 PhotonMapsData::lookup_irradiance(const glm::vec3& p, const glm::vec3& normal) const {
    if (!has_global()) return glm::vec3(0.0f);
    thread_local std::vector<Neighbor> found;
    const float r2 = global_radius * global_radius;
    // The nearest point nearly always lies on the same surface: try it alone first.
    irradiance_tree->knn(p, 1, r2, found);
    if (!found.empty() && glm::dot(irradiance[found[0].index].normal, normal) >= 0.7f)
        return irradiance[found[0].index].irradiance;
    irradiance_tree->knn(p, 8, r2, found);
    for (const Neighbor& nb : found) {
        const IrradiancePoint& ip = irradiance[nb.index];
        if (glm::dot(ip.normal, normal) >= 0.7f) return ip.irradiance;
    }
    // No precomputed point on this surface within the radius (a small or thin
    // object, a sparse corner): estimate from the photons directly. Nothing
    // farther is used: beyond the radius lies another room as often as not.
    const EstimateQuery q{p, normal, std::size_t(settings.global_k), global_radius};
    return estimate_irradiance(*global_tree, global, q);
}

} // namespace detail


std::shared_ptr<const PhotonMaps> PhotonMaps::build(const Scene& scene, const PhotonSettings& settings,
                                                    const BuildOptions& options) {
    validate(settings);
    const detail::SceneData& sd = scene.data();
    auto data = std::make_unique<detail::PhotonMapsData>();
    data->settings = settings;
    data->global_radius = float(settings.global_radius) * std::max(sd.bounds.diagonal(), 1e-30f);
    PhotonMapStats& st = data->stats;
    const Effects& fx = sd.effects;

    st.global_built = detail::decide(settings.global_map, fx.diffuse, st.global_reason);
    st.caustic_built = detail::decide(settings.caustics, fx.caustics, st.caustic_reason);
    if (!fx.light_reaches_scene.enabled) {
        // Even a forced map would stay empty: say so instead of tracing in vain.
        st.warnings.push_back("no light reaches the scene (" + fx.light_reaches_scene.reason +
                              "): no photon maps built, the image will be black");
        st.global_built = st.caustic_built = false;
        st.global_reason = st.caustic_reason = fx.light_reaches_scene.reason;
    }

    detail::BsdfOptions bsdf_options;
    bsdf_options.multiple_scattering = settings.energy_compensation != 0;
    detail::run_in_arena(options.threads, [&] {
        using detail::Clock;
        if (st.global_built && settings.global_photons > 0) {
            // Trace the global photons
            auto t0 = Clock::now();
            detail::TraceStats ts;
            data->global = detail::trace_photons(sd, detail::PhotonPass::global, settings.global_photons,
                                                 settings.max_depth, bsdf_options, settings.seed, options.progress,
                                                 options.cancel, &ts);
            st.global_emitted = ts.emitted;
            st.global_stored = data->global.size();
            st.timings.push_back({"global photon tracing", detail::seconds_since(t0)});

            t0 = Clock::now();
            data->global_tree.emplace(detail::positions_of(data->global));
            ++st.kd_trees_built;
            st.timings.push_back({"global kd-tree", detail::seconds_since(t0)});

            // Precompute irradiance at every stride-th global photon
            t0 = Clock::now();
            const std::size_t stride = std::size_t(settings.irradiance_stride);
            const std::size_t n = (data->global.size() + stride - 1) / stride;
            data->irradiance.resize(n);
            detail::ProgressReporter reporter(options.progress, options.cancel, "irradiance precompute", n);
            oneapi::tbb::parallel_for(oneapi::tbb::blocked_range<std::size_t>(0, n, 1024), [&](auto range) {
                reporter.check_cancel();
                for (std::size_t i = range.begin(); i < range.end(); ++i) {
                    const detail::Photon& ph = data->global[i * stride];
                    detail::EstimateQuery q{ph.position, ph.normal, std::size_t(settings.global_k),
                                            data->global_radius};
                    q.exclude = i * stride; // not its own photon
                    data->irradiance[i] = {ph.position, ph.normal,
                                           detail::estimate_irradiance(*data->global_tree, data->global, q)};
                }
                reporter.advance(range.size());
            });
            reporter.finish();
            std::vector<glm::vec3> pts(n);
            for (std::size_t i = 0; i < n; ++i) pts[i] = data->irradiance[i].position;
            data->irradiance_tree.emplace(pts);
            ++st.kd_trees_built;
            st.irradiance_points = n;
            st.timings.push_back({"irradiance precompute", detail::seconds_since(t0)});
        }
        if (st.caustic_built && settings.caustic_photons > 0) {
            auto t0 = Clock::now();
            detail::TraceStats ts;
            data->caustic = detail::trace_photons(sd, detail::PhotonPass::caustic, settings.caustic_photons,
                                                  settings.max_depth, bsdf_options, settings.seed, options.progress,
                                                  options.cancel, &ts);
            st.caustic_emitted = ts.emitted;
            st.caustic_stored = data->caustic.size();
            st.timings.push_back({"caustic photon tracing", detail::seconds_since(t0)});
            t0 = Clock::now();
            data->caustic_tree.emplace(detail::positions_of(data->caustic));
            ++st.kd_trees_built;
            st.timings.push_back({"caustic kd-tree", detail::seconds_since(t0)});
        }
        auto t0 = Clock::now();
        detail::make_map_caches(*data, std::max(sd.bounds.diagonal(), 1e-30f));
        st.timings.push_back({"record caches", detail::seconds_since(t0)});
    });
    return std::make_shared<const PhotonMaps>(std::move(data));
}

PhotonMaps::PhotonMaps(std::unique_ptr<detail::PhotonMapsData> data) : m_data(std::move(data)) {}
PhotonMaps::~PhotonMaps() = default;
const PhotonSettings& PhotonMaps::settings() const { return m_data->settings; }
const PhotonMapStats& PhotonMaps::stats() const { return m_data->stats; }

std::size_t PhotonMaps::bytes() const {
    const auto& d = *m_data;
    std::size_t b = sizeof(d) + (d.global.capacity() + d.caustic.capacity()) * sizeof(detail::Photon) +
                    d.irradiance.capacity() * sizeof(detail::IrradiancePoint);
    for (const auto* t : {&d.global_tree, &d.caustic_tree, &d.irradiance_tree})
        if (t->has_value()) b += (*t)->bytes();
    for (const auto* c : {&d.gather_cache, &d.caustic_cache})
        if (*c) b += (*c)->bytes();
    return b;
}

} // namespace pm
