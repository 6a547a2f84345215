#include "scene_builder.hpp"

#include <photonmap/error.hpp>
#include <photonmap/layers.hpp>
#include <photonmap/render.hpp>

#include <chrono>

namespace pmd {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Rough cost of each library phase, so progress moves evenly across the build.
// Irradiance precompute (k-NN per global photon) dominates small builds.
struct PhaseWeights {
    double load = 0.0, global = 0.0, irradiance = 0.0, caustic = 0.0;

    PhaseWeights(const pm::Scene& scene, const pm::PhotonSettings& s, bool loading) {
        const pm::Effects& fx = scene.effects();
        const bool global_on = s.global_map == pm::Toggle::on || (s.global_map == pm::Toggle::automatic && fx.diffuse.enabled);
        const bool caustic_on = s.caustics == pm::Toggle::on || (s.caustics == pm::Toggle::automatic && fx.caustics.enabled);
        if (global_on) {
            global = double(s.global_photons);
            irradiance = 8.0 * double(s.global_photons) / double(s.irradiance_stride);
        }
        if (caustic_on) caustic = 0.2 * double(s.caustic_photons);
        const double work = global + irradiance + caustic;
        load = loading ? 0.05 * (work > 0 ? work : 1.0) : 0.0;
    }
    double total() const { return load + global + irradiance + caustic; }
    // Overall fraction when `phase` is `fraction` done.
    double overall(std::string_view phase, double fraction) const {
        const double t = total();
        if (t <= 0.0) return fraction;
        double before = load, w = 0.0;
        if (phase == "global photons") w = global;
        else if (phase == "irradiance precompute") before += global, w = irradiance;
        else if (phase == "caustic photons") before += global + irradiance, w = caustic;
        else return before / t;
        return (before + w * fraction) / t;
    }
};

} // namespace

pm::LoadOptions upload_options(const std::string& source_name, const SceneLighting& lighting,
                               const pm::JsonLimits& json) {
    pm::LoadOptions options;
    apply(lighting, options);
    options.allow_external_files = false;
    options.source_name = source_name;
    options.json = json;
    return options;
}

std::shared_ptr<const pm::Scene> load_upload(std::span<const unsigned char> bytes, const std::string& source_name,
                                             const SceneLighting& lighting) {
    return pm::Scene::load_from_memory(bytes, upload_options(source_name, lighting));
}

BuildFunction make_scene_builder(SceneStore& store, Metrics& metrics, pm::ThreadSettings threads) {
    return [&store, &metrics, threads](const std::string& id, std::shared_ptr<const pm::Scene> scene,
                                       BuildContext& ctx) -> AssetsPtr {
        const auto t_start = Clock::now();
        const std::optional<StoredScene> stored = store.get(id);
        if (!stored) throw pm::SceneError("scene " + id + " is no longer stored");
        auto assets = std::make_shared<SceneAssets>();
        BuildRecord& rec = assets->record;

        const bool loading = !scene;
        if (loading) {
            ctx.report("scene load + BVH", 0.0);
            const auto t0 = Clock::now();
            const std::vector<unsigned char> bytes = store.read_bytes(id);
            if (ctx.cancel_token().is_cancelled()) throw pm::Cancelled();
            scene = load_upload(bytes, id, stored->lighting);
            rec.timings.push_back({"scene load + BVH", seconds_since(t0)});
        }
        const PhaseWeights weights(*scene, stored->photon_settings, loading);
        pm::BuildOptions options;
        options.cancel = &ctx.cancel_token();
        options.threads = threads;
        options.progress = [&ctx, &weights](std::string_view phase, double f) {
            ctx.report(phase, weights.overall(phase, f));
        };
        auto maps = pm::PhotonMaps::build(*scene, stored->photon_settings, options);

        rec.stats = maps->stats();
        rec.timings.insert(rec.timings.end(), rec.stats.timings.begin(), rec.stats.timings.end());
        rec.timings.push_back({"build total", seconds_since(t_start)});
        rec.scene_bytes = scene->bytes();
        rec.map_bytes = maps->bytes();
        for (const pm::Layer l : pm::planned_layers(*scene, *maps)) rec.layers.push_back(pm::to_string(l));
        metrics.photons_traced.inc(rec.stats.global_emitted + rec.stats.caustic_emitted);
        metrics.kdtrees_built.inc(rec.stats.kd_trees_built);
        assets->scene = std::move(scene);
        assets->maps = std::move(maps);
        return assets;
    };
}

} // namespace pmd
