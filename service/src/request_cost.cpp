#include "request_cost.hpp"
#include "api_error.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace pmd {

namespace {

std::string gib(double bytes) {
    char buf[48];
    std::snprintf(buf, sizeof buf, "%.2f GiB", bytes / double(1ull << 30));
    return buf;
}

std::string secs(double s) {
    char buf[48];
    std::snprintf(buf, sizeof buf, "%.1f s", s);
    return buf;
}

std::atomic<double> g_cost_scale{1.0};

} // namespace

void set_cost_scale(double scale) { g_cost_scale = scale > 0.0 ? scale : 1.0; }
double cost_scale() { return g_cost_scale; }

pm::BuildCost predict_build(const pm::WorkProfile& work, const pm::PhotonSettings& photons,
                            pm::ThreadSettings threads) {
    pm::BuildCost c = pm::estimate_build(work, photons, threads);
    c.seconds *= cost_scale();
    return c;
}

pm::FrameCost predict_frame_model(const pm::WorkProfile& work, const pm::PhotonSettings& photons,
                                  const pm::RenderSettings& render) {
    pm::FrameCost c = pm::estimate_frame(work, photons, render);
    c.seconds *= cost_scale();
    c.cold_seconds *= cost_scale();
    return c;
}

nlohmann::json work_json(const pm::WorkProfile& w) {
    return {{"triangles", w.triangles},
            {"lights", w.lights},
            {"environment", w.environment},
            {"global_map", w.global_map},
            {"caustic_map", w.caustic_map},
            {"global_stored_per_emitted", w.global_stored_per_emitted},
            {"caustic_stored_per_emitted", w.caustic_stored_per_emitted},
            {"pilot_photons", w.pilot_photons},
            {"camera_glossy", w.camera_glossy},
            {"camera_specular", w.camera_specular},
            {"camera_miss", w.camera_miss}};
}

std::optional<pm::WorkProfile> stored_work(const StoredScene& stored) {
    const auto it = stored.summary.find("work");
    if (it == stored.summary.end() || !it->is_object()) return std::nullopt;
    try {
        pm::WorkProfile w;
        w.triangles = it->at("triangles").get<std::size_t>();
        w.lights = it->at("lights").get<std::size_t>();
        w.environment = it->value("environment", false);
        w.global_map = it->at("global_map").get<bool>();
        w.caustic_map = it->at("caustic_map").get<bool>();
        w.global_stored_per_emitted = it->at("global_stored_per_emitted").get<double>();
        w.caustic_stored_per_emitted = it->at("caustic_stored_per_emitted").get<double>();
        w.pilot_photons = it->value("pilot_photons", std::uint64_t(0));
        w.camera_glossy = it->value("camera_glossy", 0.0);
        w.camera_specular = it->value("camera_specular", 0.0);
        w.camera_miss = it->value("camera_miss", 0.0);
        return w;
    } catch (const nlohmann::json::exception&) {
        return std::nullopt;
    }
}

CostBudgets cost_budgets(const ServiceConfig& config) {
    CostBudgets b;
    // The cache budget, but never under 256 MiB: a cache budget set tiny (to
    // evict at once) still lets small scenes build; one scene may pass the
    // budget until the next is built (map_cache.hpp).
    b.max_build_bytes = config.limits.max_build_bytes > 0 ? config.limits.max_build_bytes
                                                          : std::max(config.cache_bytes, std::size_t(256) << 20);
    b.max_build_seconds =
        config.limits.max_build_seconds > 0.0 ? config.limits.max_build_seconds : 5.0 * config.request_timeout;
    b.max_frame_seconds =
        config.limits.max_frame_seconds > 0.0 ? config.limits.max_frame_seconds : config.request_timeout;
    return b;
}

void admit_build(const CostBudgets& budgets, const pm::BuildCost& predicted) {
    if (double(predicted.peak_bytes) > double(budgets.max_build_bytes))
        throw ApiError(413, "too_costly",
                       "the photon map build is predicted to peak at " + gib(double(predicted.peak_bytes)) +
                           ", over the limit of " + gib(double(budgets.max_build_bytes)) +
                           " (--max-build-bytes); ask for fewer global_photons / caustic_photons")
            .with_details({{"parameter", "--max-build-bytes"},
                           {"predicted", predicted.peak_bytes},
                           {"limit", budgets.max_build_bytes}});
    if (predicted.seconds > budgets.max_build_seconds)
        throw ApiError(413, "too_costly",
                       "the photon map build is predicted to take " + secs(predicted.seconds) +
                           ", over the limit of " + secs(budgets.max_build_seconds) +
                           " (--max-build-seconds); ask for fewer global_photons / caustic_photons")
            .with_details({{"parameter", "--max-build-seconds"},
                           {"predicted", predicted.seconds},
                           {"limit", budgets.max_build_seconds}});
}

void admit_frame(const CostBudgets& budgets, const pm::FrameCost& predicted, const pm::RenderSettings& render) {
    if (predicted.seconds <= budgets.max_frame_seconds) return;
    std::ostringstream what;
    what << render.width << "x" << render.height << " at spp " << render.spp;
    if (render.max_spp > render.spp) what << " (up to " << render.max_spp << " where refined)";
    throw ApiError(413, "too_costly",
                   "the frame (" + what.str() + ") is predicted to take " + secs(predicted.seconds) +
                       ", over the limit of " + secs(budgets.max_frame_seconds) +
                       " (--max-frame-seconds); ask for fewer pixels or samples, or tiles (region=)")
        .with_details({{"parameter", "--max-frame-seconds"},
                       {"frame", {{"width", render.width}, {"height", render.height}, {"spp", render.spp},
                                  {"max_spp", render.max_spp}}},
                       {"predicted", predicted.seconds},
                       {"limit", budgets.max_frame_seconds}});
}

std::size_t available_memory_bytes() {
    std::ifstream in("/proc/meminfo");
    std::string key;
    std::size_t kb = 0;
    std::string unit;
    while (in >> key >> kb >> unit)
        if (key == "MemAvailable:") return kb * 1024;
    return 0;
}

nlohmann::json build_cost_json(const pm::BuildCost& c) {
    return {{"build_seconds", c.seconds},
            {"build_bytes", c.peak_bytes},
            {"map_bytes", c.map_bytes},
            {"global_stored", c.global_stored},
            {"caustic_stored", c.caustic_stored}};
}

nlohmann::json frame_cost_json(const pm::FrameCost& c, bool calibrated) {
    return {{"frame_seconds", c.seconds},
            {"cold_frame_seconds", c.cold_seconds},
            {"samples_per_pixel", c.samples_per_pixel},
            {"rmse", c.rmse},
            {"calibrated", calibrated}};
}

CostCalibration::Prediction CostCalibration::frame(const std::string& id, const pm::WorkProfile& work,
                                                   const pm::PhotonSettings& photons,
                                                   const pm::RenderSettings& render) const {
    Prediction p{predict_frame_model(work, photons, render), false};
    std::lock_guard lock(m_mutex);
    const auto it = m_scenes.find(id);
    if (it == m_scenes.end() || it->second.frames == 0) return p;
    const Observed& o = it->second;
    p.calibrated = true;
    p.cost.seconds *= o.seconds_ratio;
    p.cost.cold_seconds *= o.seconds_ratio;
    // Sampling noise scales as one over the root of the samples; the maps' share stays.
    const double noise = o.noise * std::sqrt(o.samples_per_pixel / std::max(1e-9, p.cost.samples_per_pixel));
    p.cost.rmse = std::hypot(noise, o.photon_map);
    return p;
}

void CostCalibration::observe(const std::string& id, double model_seconds, double seconds,
                              const pm::ErrorEstimate& error, double samples_per_pixel) {
    if (!(model_seconds > 0.0) || !(seconds > 0.0)) return;
    std::lock_guard lock(m_mutex);
    Observed& o = m_scenes[id];
    const double ratio = std::clamp(seconds / model_seconds, 0.01, 100.0);
    o.seconds_ratio = o.frames == 0 ? ratio : 0.7 * o.seconds_ratio + 0.3 * ratio;
    ++o.frames;
    o.noise = error.noise;
    o.photon_map = error.photon_map;
    o.samples_per_pixel = std::max(1e-9, samples_per_pixel);
}

void CostCalibration::forget(const std::string& id) {
    std::lock_guard lock(m_mutex);
    m_scenes.erase(id);
}

} // namespace pmd
