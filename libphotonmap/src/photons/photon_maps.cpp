#include "photon_maps_data.hpp"

#include "photon_tracer.hpp"
#include "kd_tree_leaf_sizes.hpp"
#include "radiance_estimate.hpp"
#include "map_caches.hpp"
#include "../core/progress_reporter.hpp"
#include "../core/thread_arena.hpp"
#include "../scene/scene_data.hpp"
#include <photonmap/error.hpp>

#include <oneapi/tbb/parallel_for.h>
#include <glm/geometric.hpp>

#include <algorithm>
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

// One photon map, global or caustic: trace its photons and store them (the
// kd-tree and the packed photons), timing both and counting them in the stats.
// slot_of_input receives each traced photon's slot (PhotonStore).
PhotonStore build_map(const SceneData& sd, PhotonPass pass, std::uint64_t photons, const PhotonSettings& settings,
                      const BsdfOptions& bsdf, const BuildOptions& options, PhotonMapStats& st,
                      std::vector<std::uint32_t>* slot_of_input = nullptr) {
    const bool global = pass == PhotonPass::global;
    const std::string name = global ? "global" : "caustic";
    auto t0 = Clock::now();
    TraceStats ts;
    const std::vector<Photon> traced = trace_photons(sd, pass, photons, settings.max_depth, bsdf, settings.seed,
                                                     options.progress, options.cancel, &ts);
    (global ? st.global_emitted : st.caustic_emitted) = ts.emitted;
    (global ? st.global_stored : st.caustic_stored) = traced.size();
    st.timings.push_back({name + " photon tracing", seconds_since(t0)});

    t0 = Clock::now();
    PhotonStore store(traced, settings.seed,
                      global ? RngDomain::global_photon_rounding : RngDomain::caustic_photon_rounding,
                      slot_of_input, global ? kGlobalLeafSize : kCausticLeafSize);
    ++st.kd_trees_built;
    st.timings.push_back({name + " kd-tree", seconds_since(t0)});
    return store;
}

// Irradiance at every stride-th global photon in the tracer's order (not the
// tree's: which photons carry a point must not depend on how float rounding
// shaped the tree), each estimate excluding its own photon.
IrradiancePoints precompute_irradiance(const PhotonMapsData& data, const std::vector<std::uint32_t>& slot_of_input,
                                       const BuildOptions& options) {
    const PhotonStore& global = data.global;
    const std::size_t stride = std::size_t(data.settings.irradiance_stride);
    const std::size_t n = (global.size() + stride - 1) / stride;
    std::vector<IrradiancePoint> points(n);
    // Estimated in tree order, not the tracer's: consecutive queries then
    // visit the same leaves (the same values, each depends on its point alone).
    std::vector<std::uint32_t> by_slot(n);
    for (std::size_t i = 0; i < n; ++i) by_slot[i] = std::uint32_t(i);
    std::sort(by_slot.begin(), by_slot.end(),
              [&](std::uint32_t a, std::uint32_t b) { return slot_of_input[a * stride] < slot_of_input[b * stride]; });
    ProgressReporter reporter(options.progress, options.cancel, "irradiance precompute", n);
    oneapi::tbb::parallel_for(oneapi::tbb::blocked_range<std::size_t>(0, n, 1024), [&](auto range) {
        reporter.check_cancel();
        for (std::size_t j = range.begin(); j < range.end(); ++j) {
            const std::size_t i = by_slot[j];
            const std::uint32_t slot = slot_of_input[i * stride];
            EstimateQuery q{global.position(slot), global.normal(slot), std::size_t(data.settings.global_k),
                            data.global_radius};
            q.exclude = slot;
            float r = 0.0f;
            const glm::vec3 e = estimate_irradiance(global, q, &r);
            points[i] = {q.position, q.normal, e, r};
        }
        reporter.advance(range.size());
    });
    reporter.finish();
    return IrradiancePoints(points, data.settings.seed);
}

} // namespace

std::optional<std::uint32_t> PhotonMapsData::nearest_point(const glm::vec3& p, const glm::vec3& normal) const {
    if (irradiance.size() == 0) return std::nullopt;
    thread_local std::vector<Neighbor> found;
    const float r2 = global_radius * global_radius;
    // The nearest point nearly always lies on the same surface: try it alone first.
    irradiance.tree().knn(p, 1, r2, found);
    if (!found.empty() && glm::dot(irradiance.normal(found[0].index), normal) >= 0.7f) return found[0].index;
    irradiance.tree().knn(p, 8, r2, found);
    for (const Neighbor& nb : found)
        if (glm::dot(irradiance.normal(nb.index), normal) >= 0.7f) return nb.index;
    return std::nullopt;
}

glm::vec3 PhotonMapsData::lookup_irradiance(const glm::vec3& p, const glm::vec3& normal) const {
    if (!has_global()) return glm::vec3(0.0f);
    if (const auto slot = nearest_point(p, normal)) return irradiance.irradiance(*slot);
    // No precomputed point on this surface within the radius (a small or thin
    // object, a sparse corner), or no precompute: estimate from the photons
    // directly. Nothing farther is used: beyond the radius lies another room
    // as often as not.
    return estimate_irradiance(global, {p, normal, std::size_t(settings.global_k), global_radius});
}

float PhotonMapsData::global_disc_radius(const glm::vec3& p, const glm::vec3& normal) const {
    if (const auto slot = nearest_point(p, normal)) return irradiance.radius(*slot);
    float r = global_radius;
    if (has_global()) estimate_irradiance(global, {p, normal, std::size_t(settings.global_k), global_radius}, &r);
    return r;
}

float PhotonMapsData::caustic_disc_radius(const glm::vec3& p, const glm::vec3& normal, int k, float max_radius) const {
    float r = max_radius;
    if (has_caustic()) estimate_irradiance(caustic, {p, normal, std::size_t(k), max_radius}, &r);
    return r;
}

} // namespace detail


std::shared_ptr<const PhotonMaps> PhotonMaps::build(const Scene& scene, const PhotonSettings& settings,
                                                    const BuildOptions& options) {
    validate(settings);
    const detail::SceneData& sd = scene.data();
    auto data = std::make_unique<detail::PhotonMapsData>();
    data->settings = settings;
    if (options.gather_record_rays > 0) data->gather_record_rays = options.gather_record_rays;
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
        std::vector<std::uint32_t> global_slot_of_input;
        if (st.global_built && settings.global_photons > 0) {
            data->global = detail::build_map(sd, detail::PhotonPass::global, settings.global_photons, settings,
                                             bsdf_options, options, st, &global_slot_of_input);
            if (settings.irradiance_stride > 0) {
                const auto t0 = Clock::now();
                data->irradiance = detail::precompute_irradiance(*data, global_slot_of_input, options);
                ++st.kd_trees_built;
                st.irradiance_points = data->irradiance.size();
                st.timings.push_back({"irradiance precompute", detail::seconds_since(t0)});
            }
        }
        if (st.caustic_built && settings.caustic_photons > 0)
            data->caustic = detail::build_map(sd, detail::PhotonPass::caustic, settings.caustic_photons, settings,
                                              bsdf_options, options, st);
        auto t0 = Clock::now();
        std::vector<detail::RecordSite> caustic_sites;
        if (data->has_caustic() && options.caustic_records) {
            const std::vector<detail::Photon> sites = detail::trace_photons(
                sd, detail::PhotonPass::caustic, settings.caustic_photons / detail::kCausticSiteStride,
                settings.max_depth, bsdf_options, settings.seed, {}, options.cancel, nullptr,
                detail::RngDomain::caustic_record_sites);
            caustic_sites.reserve(sites.size());
            for (const detail::Photon& ph : sites) caustic_sites.push_back({ph.position, ph.normal});
        }
        detail::make_map_caches(*data, std::max(sd.bounds.diagonal(), 1e-30f), global_slot_of_input, caustic_sites,
                                options.gather_record_stride);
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
    std::size_t b = sizeof(d) - 2 * sizeof(detail::PhotonStore) - sizeof(detail::IrradiancePoints) +
                    d.global.bytes() + d.caustic.bytes() + d.irradiance.bytes();
    for (const auto* c : {&d.gather_cache, &d.caustic_cache})
        if (*c) b += (*c)->bytes();
    return b;
}

} // namespace pm
