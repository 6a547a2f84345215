#include "scene_builder.hpp"

#include "request_cost.hpp"

#include <photonmap/error.hpp>
#include <photonmap/layers.hpp>
#include <photonmap/render.hpp>

#include <cstdio>
#include <thread>
#include <fstream>
#include <unistd.h>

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

std::size_t resident_bytes() {
    std::ifstream statm("/proc/self/statm");
    std::size_t pages = 0, resident = 0;
    statm >> pages >> resident;
    return resident * std::size_t(sysconf(_SC_PAGESIZE));
}

std::string mb(double bytes) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.0f MB", bytes / 1e6);
    return buf;
}

// Holds a build to its prediction: it does not start when its predicted
// peak is above the memory free, and it is stopped (BuildOverBudget) once
// its resident growth passes the predicted peak times the model's bound
// (plus 256 MiB), or its time the predicted seconds times the bound and the
// machine's contention (plus 10 s).
class BuildGuard {
public:
    BuildGuard(const pm::BuildCost& predicted, BuildContext& ctx) : m_predicted(predicted), m_ctx(ctx) {
        const pm::CostBounds b = pm::cost_bounds();
        m_max_seconds = predicted.seconds * b.build_seconds;
        m_max_bytes = double(predicted.peak_bytes) * b.build_bytes + double(std::size_t(256) << 20);
        const std::size_t free = available_memory_bytes();
        if (free > 0 && double(predicted.peak_bytes) > double(free))
            throw BuildOverBudget("the build is predicted to peak at " + mb(double(predicted.peak_bytes)) +
                                  ", more than the " + mb(double(free)) + " of memory free now; not started");
        m_base = resident_bytes();
    }
    const pm::CancelToken* token() const { return &m_token; }
    // At every progress report: forwards the cache's cancel, checks the budget.
    void check() {
        if (m_ctx.cancel_token().is_cancelled()) m_token.cancel();
        if (!m_reason.empty()) return;
        const double s = std::chrono::duration<double>(Clock::now() - m_start).count();
        const std::size_t rss = resident_bytes();
        if (rss > m_base) m_peak = std::max(m_peak, rss - m_base);
        char msg[256];
        // The prediction is for a quiet machine: a build sharing the cores
        // with others (load above the cores) is allowed that much longer.
        const double limit = m_max_seconds * contention() + kSlackSeconds;
        if (s > limit) {
            std::snprintf(msg, sizeof msg,
                          "the build overran its prediction: %.1f s against a predicted %.1f s (stopped past %.1f s: "
                          "the model's bound, the machine's load and %.0f s of slack)",
                          s, m_predicted.seconds, limit, kSlackSeconds);
            m_reason = msg;
        } else {
            // The process grows by every build running, not this one alone:
            // held to their predicted peaks together.
            const double others = double(m_ctx.running_peak_bytes()) - double(m_predicted.peak_bytes);
            const double max_bytes = m_max_bytes + std::max(0.0, others) * pm::cost_bounds().build_bytes;
            if (double(m_peak) > max_bytes)
                m_reason = "the build overran its prediction: the process grew " + mb(double(m_peak)) +
                           " against a predicted " + mb(double(m_predicted.peak_bytes)) + " peak (" +
                           mb(std::max(0.0, others)) + " for the other builds running; stopped past " +
                           mb(max_bytes) + ", the model's bound)";
        }
        if (!m_reason.empty()) m_token.cancel();
    }
    // Rethrows a cancellation the guard caused as BuildOverBudget.
    [[noreturn]] void rethrow() const {
        if (!m_reason.empty()) throw BuildOverBudget(m_reason);
        throw;
    }
    std::size_t peak() const { return m_peak; }

private:
    static constexpr double kSlackSeconds = 10.0;
    // Runnable work per core (1-minute load average), at least 1.
    static double contention() {
        double load = 0.0;
        std::ifstream("/proc/loadavg") >> load;
        const double cores = std::max(1u, std::thread::hardware_concurrency());
        return std::max(1.0, load / cores);
    }

    pm::BuildCost m_predicted;
    BuildContext& m_ctx;
    pm::CancelToken m_token;
    double m_max_seconds = 0.0, m_max_bytes = 0.0;
    std::size_t m_base = 0, m_peak = 0;
    Clock::time_point m_start = Clock::now();
    std::string m_reason;
};

} // namespace

pm::LoadOptions upload_options(const std::string& source_name, const SceneLighting& lighting,
                               const pm::JsonLimits& json, std::size_t max_texture_bytes) {
    pm::LoadOptions options;
    options.max_texture_bytes = max_texture_bytes;
    apply(lighting, options);
    options.allow_external_files = false;
    options.source_name = source_name;
    options.json = json;
    return options;
}

std::shared_ptr<const pm::Scene> load_upload(std::span<const unsigned char> bytes, const std::string& source_name,
                                             const SceneLighting& lighting, std::size_t max_texture_bytes) {
    return pm::Scene::load_from_memory(bytes, upload_options(source_name, lighting, {}, max_texture_bytes));
}

BuildFunction make_scene_builder(SceneStore& store, Metrics& metrics, pm::ThreadSettings threads,
                                 std::size_t max_texture_bytes) {
    return [&store, &metrics, threads, max_texture_bytes](const std::string& id, std::shared_ptr<const pm::Scene> scene,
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
            scene = load_upload(bytes, id, stored->lighting, max_texture_bytes);
            rec.timings.push_back({"scene load + BVH", seconds_since(t0)});
        }
        const PhaseWeights weights(*scene, stored->photon_settings, loading);
        const std::optional<pm::WorkProfile> work = stored_work(*stored);
        const pm::WorkProfile profile = work ? *work : pm::profile_work(*scene, stored->photon_settings);
        BuildGuard guard(predict_build(profile, stored->photon_settings, threads), ctx);
        pm::BuildOptions options;
        options.cancel = guard.token();
        options.threads = threads;
        options.progress = [&ctx, &weights, &guard](std::string_view phase, double f) {
            guard.check();
            ctx.report(phase, weights.overall(phase, f));
        };
        std::shared_ptr<const pm::PhotonMaps> maps;
        try {
            maps = pm::PhotonMaps::build(*scene, stored->photon_settings, options);
        } catch (const pm::Cancelled&) {
            guard.rethrow();
        }
        guard.check();
        rec.peak_bytes = guard.peak();

        rec.stats = maps->stats();
        rec.timings.insert(rec.timings.end(), rec.stats.timings.begin(), rec.stats.timings.end());
        rec.seconds = seconds_since(t_start);
        rec.timings.push_back({"build total", rec.seconds});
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
