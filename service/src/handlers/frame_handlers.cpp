// GET /v1/scenes/{id}/frame: one frame from the cached photon maps. The same
// code serves the frames of camera paths (path_handlers.cpp).
#include "frame_handlers.hpp"
#include "../api_error.hpp"
#include "../camera_path.hpp"
#include "../frame_job.hpp"
#include "../request_cost.hpp"

#include <photonmap/error.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <future>
#include <thread>

namespace pmd {

namespace {

std::string ms(double seconds) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.1f", seconds * 1000.0);
    return buf;
}

[[noreturn]] void throw_corrupt(const StoredScene& s) {
    throw ApiError(409, "corrupt",
                   "the stored copy of scene " + s.id + " is corrupt (" + s.corrupt +
                       "); upload the scene again to repair it");
}

// Frames waiting for a build hold their HTTP thread (httplib 0.11 cannot
// answer later from another thread), so at most --max-waiting-frames wait at
// once; the others are told to come back (503 + Retry-After) without waiting.
std::atomic<int> g_waiting_frames{0};

struct WaitSlot {
    bool held = false;
    explicit WaitSlot(int max) {
        held = g_waiting_frames.fetch_add(1) < max;
        if (!held) g_waiting_frames.fetch_sub(1);
    }
    ~WaitSlot() {
        if (held) g_waiting_frames.fetch_sub(1);
    }
};

// The scene's built assets, waiting up to wait_s for a build; cache errors as API errors.
MapCache::Acquired acquire_assets(ServiceContext& ctx, const std::string& id, double wait_s, const std::string& tenant) {
    try {
        const std::optional<CacheEntryInfo> info = ctx.cache.info(id);
        if (info && info->status == BuildStatus::ready) return ctx.cache.acquire(id, std::chrono::milliseconds(0));
        const WaitSlot slot(ctx.config.limits.max_waiting_frames);
        if (!slot.held) wait_s = 0.0;
        return ctx.cache.acquire(id, std::chrono::milliseconds(std::llround(wait_s * 1000.0)), tenant);
    } catch (const NotReady& e) {
        const int retry = e.progress >= 0.5 ? 1 : 2;
        char msg[160];
        std::snprintf(msg, sizeof msg, "the photon maps of scene %s are still %s (%.0f%%); retry later", id.c_str(),
                      to_string(e.status), e.progress * 100.0);
        throw ApiError(503, "not_ready", msg, {{"Retry-After", std::to_string(retry)}});
    } catch (const BuildFailed& e) {
        if (e.code == BuildError::cancelled && !ctx.scenes.get(id))
            throw ApiError(404, "not_found", "scene " + id + " was deleted while its photon maps were being built");
        // The build found scene.bin failing its content hash (the store marked it).
        if (const std::optional<StoredScene> s = ctx.scenes.get(id); s && !s->corrupt.empty())
            throw_corrupt(*s);
        if (e.code == BuildError::cancelled)
            throw ApiError(503, "not_ready", "the build was cancelled: " + std::string(e.what()), {{"Retry-After", "1"}});
        if (e.code == BuildError::invalid_scene) throw ApiError(422, "invalid_scene", e.what());
        if (e.code == BuildError::out_of_memory) throw ApiError(503, "out_of_memory", e.what());
        if (e.code == BuildError::over_budget) throw ApiError(413, "too_costly", e.what());
        throw ApiError(500, "internal", std::string("the build failed: ") + e.what());
    }
}

} // namespace

std::optional<pm::Camera> check_camera(const StoredScene& stored, const CameraSpec& spec) {
    if (const auto* look = std::get_if<LookAtCamera>(&spec)) {
        try {
            return pm::Camera::look_at(look->eye, look->target, look->up, look->yfov);
        } catch (const pm::SettingsError& e) {
            throw QueryError("eye", e.what());
        }
    }
    // The scene's camera N, checked against the analysis stored at upload so
    // that a bad index never starts a build. Without cameras in the file the
    // library provides a default camera 0.
    const std::size_t index = std::get<SceneCamera>(spec).index;
    const std::size_t count = std::max<std::size_t>(1, stored.summary.value("cameras", std::size_t(0)));
    if (index >= count)
        throw QueryError("camera", "camera: index " + std::to_string(index) + " out of range (the scene has " +
                                       std::to_string(count) + ")");
    return std::nullopt;
}

FramePrediction predict_frame(ServiceContext& ctx, const StoredScene& stored, const FrameQuery& query) {
    FramePrediction p;
    const std::optional<pm::WorkProfile> work = stored_work(stored);
    if (!work) return p;
    pm::RenderSettings rs = query.render;
    if (query.region) {
        rs.width = query.region->width();
        rs.height = query.region->height();
    }
    const pm::FrameCost model = predict_frame_model(*work, stored.photon_settings, rs);
    const CostCalibration::Prediction cal = ctx.costs.frame(stored.id, *work, stored.photon_settings, rs);
    p.known = true;
    p.model_seconds = model.seconds;
    p.model_cold_seconds = model.cold_seconds;
    p.cost = cal.cost;
    p.calibrated = cal.calibrated;
    // A stopping rule changes the work: a time budget caps it; a target error
    // takes rounds of spp until the predicted noise reaches it.
    if (query.target_error > 0.0 && p.cost.rmse > query.target_error) {
        // Noise falls as one over the root of the samples: (rmse / target)^2
        // times the samples at most (the maps' share only makes it stop sooner).
        const double factor = (p.cost.rmse / query.target_error) * (p.cost.rmse / query.target_error);
        p.cost.seconds *= std::min(64.0, factor);
    }
    if (query.time_budget > 0.0) {
        p.cost.seconds = std::min(p.cost.seconds, query.time_budget);
        p.cost.cold_seconds = std::min(p.cost.cold_seconds, query.time_budget);
    }
    return p;
}

HttpResponse serve_frame(ServiceContext& ctx, const StoredScene& stored, const FrameQuery& query,
                         const std::optional<pm::Camera>& path_camera, const std::string& tenant) {
    // Validate the camera before anything is built or queued.
    std::optional<pm::Camera> camera = path_camera ? path_camera : check_camera(stored, query.camera);
    if (!stored.corrupt.empty()) throw_corrupt(stored);
    // What the frame will cost, refused (413) or charged to the tenant's work
    // quota (429) before any build is waited for or any ray traced.
    const FramePrediction predicted = predict_frame(ctx, stored, query);
    if (predicted.known) {
        admit_frame(cost_budgets(ctx.config), predicted.cost, query.render);
        ctx.tenants.take_work(tenant, predicted.cost.seconds);
    }

    // The build shown to this tenant (tenants.hpp) is waited for like a real one.
    double wait_s = query.wait_seconds;
    if (const std::optional<OwnerRecord> own = ctx.tenants.record(stored.id, tenant)) {
        const std::int64_t left = own->shown_until_ms - now_ms();
        if (left > 0) {
            const WaitSlot slot(ctx.config.limits.max_waiting_frames);
            const double span = double(std::max<std::int64_t>(1, own->shown_until_ms - own->shown_from_ms));
            if (!slot.held || double(left) > wait_s * 1000.0) {
                const double progress = std::clamp(1.0 - double(left) / span, 0.0, 0.99);
                char msg[160];
                std::snprintf(msg, sizeof msg, "the photon maps of scene %s are still building (%.0f%%); retry later",
                              stored.id.c_str(), progress * 100.0);
                throw ApiError(503, "not_ready", msg, {{"Retry-After", progress >= 0.5 ? "1" : "2"}});
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(left));
            wait_s = std::max(0.0, wait_s - double(left) / 1000.0);
        }
    }
    const MapCache::Acquired acquired = acquire_assets(ctx, stored.id, wait_s, tenant);
    const AssetsPtr& assets = acquired.assets;
    const bool cold = assets->frames_started.fetch_add(1) == 0;
    const double predicted_s = cold ? predicted.cost.cold_seconds : predicted.cost.seconds;

    auto job = std::make_shared<FrameJob>();
    // A scene camera comes from the loaded scene: exactly what the library
    // renders. So does a pose that only float rounding separates from one.
    if (camera) {
        const pm::Scene& scene = *assets->scene;
        const std::vector<pm::Camera> own = scene.cameras().empty() ? std::vector{scene.camera(0)} : scene.cameras();
        if (const auto i = matching_camera(own, *camera)) camera = own[*i];
    }
    job->camera = camera ? *camera : assets->scene->camera(std::get<SceneCamera>(query.camera).index);
    job->assets = assets;
    job->settings = query.render;
    job->layer = query.layer;
    job->format = query.format;
    job->exposure = query.exposure;
    job->tone = query.tone;
    job->aux_layers = query.aux_layers && query.format == ImageFormat::exr;
    job->scene_id = stored.id;
    job->region = query.region;
    job->target_error = query.target_error;
    job->time_budget = query.time_budget;
    job->predicted_seconds = predicted_s;
    std::future<FrameResult> result = job->promise.get_future();

    try {
        RenderQueue::Job queued;
        queued.cancel = job->cancel;
        queued.tenant = tenant;
        queued.cost = job->first_slice_seconds();
        queued.remaining = predicted_s;
        queued.slice = [job] { return job->slice(); };
        ctx.renders.submit(std::move(queued));
    } catch (const QueueFull& e) {
        ctx.metrics.renders_rejected.inc();
        throw ApiError(429, "queue_full",
                       "the render queue is full (" + std::to_string(ctx.renders.capacity()) +
                           " waiting); retry after " + std::to_string(e.retry_after_s) + " s",
                       {{"Retry-After", std::to_string(e.retry_after_s)}});
    } catch (const QueueStopped& e) {
        throw ApiError(503, "not_ready", e.what(), {{"Retry-After", "1"}});
    }

    const auto timeout = std::chrono::duration<double>(ctx.config.request_timeout);
    if (result.wait_for(timeout) != std::future_status::ready) {
        job->cancel->cancel();
        ctx.metrics.renders_cancelled.inc();
        throw ApiError(503, "timeout", "the frame took longer than the request timeout of " +
                                           ms(ctx.config.request_timeout) + " ms",
                       {{"Retry-After", "5"}});
    }
    FrameResult frame;
    try {
        frame = result.get();
    } catch (const LayerAbsent& e) {
        throw ApiError(409, "conflict", e.what());
    } catch (const pm::Cancelled&) {
        ctx.metrics.renders_cancelled.inc();
        throw ApiError(503, "not_ready", "the render was cancelled (the server is shutting down)", {{"Retry-After", "1"}});
    } catch (const std::future_error&) {
        ctx.metrics.renders_cancelled.inc();
        throw ApiError(503, "not_ready", "the render was dropped (the server is shutting down)", {{"Retry-After", "1"}});
    }
    ctx.metrics.frames_rendered.inc();
    if (predicted.known)
        ctx.costs.observe(stored.id, cold ? predicted.model_cold_seconds : predicted.model_seconds, frame.gather_s,
                          frame.error, frame.mean_spp);

    HttpResponse r;
    r.status = 200;
    r.content_type = frame.content_type;
    r.body = std::move(frame.bytes);
    std::string timing = "queue;dur=" + ms(frame.queue_s) + ", gather;dur=" + ms(frame.gather_s) +
                         ", encode;dur=" + ms(frame.encode_s);
    if (!acquired.hit) timing = "build;dur=" + ms(acquired.waited_s) + ", " + timing;
    r.header("Server-Timing", timing);
    r.header("X-Photonmap-Cache", acquired.hit ? "hit" : "miss");
    r.header("X-Photonmap-Scene", stored.id);
    r.header("X-Photonmap-Layers", frame.layers);
    char num[48];
    std::snprintf(num, sizeof num, "%.4f", predicted_s);
    if (predicted.known) r.header("X-Photonmap-Predicted-Seconds", num);
    std::snprintf(num, sizeof num, "%.6f", frame.error.rmse);
    r.header("X-Photonmap-Error", num);
    std::snprintf(num, sizeof num, "noise=%.6f, photon_map=%.6f", frame.error.noise, frame.error.photon_map);
    r.header("X-Photonmap-Error-Parts", num);
    r.header("X-Photonmap-Stopped-By", frame.stopped_by);
    r.header("X-Photonmap-Rounds", std::to_string(frame.rounds));
    if (query.region)
        r.header("X-Photonmap-Region", std::to_string(query.region->x0) + "," + std::to_string(query.region->y0) + "," +
                                           std::to_string(query.region->x1) + "," + std::to_string(query.region->y1));
    return r;
}

namespace {

// GET /v1/scenes/{id}/estimate: what a frame with these parameters would
// cost and how close it would come, without rendering (or building) anything.
HttpResponse estimate_frame(ServiceContext& ctx, const HttpRequest& req) {
    const StoredScene stored = require_scene(ctx, req.param("id"), req.tenant);
    const FrameQuery query = parse_frame_query(req.query, ctx.config.limits, true);
    (void)check_camera(stored, query.camera);
    const std::optional<pm::WorkProfile> work = stored_work(stored);
    if (!work)
        throw ApiError(409, "conflict", "scene " + stored.id + " was stored without a work profile; upload it again");
    const FramePrediction frame = predict_frame(ctx, stored, query);
    const pm::BuildCost build = predict_build(*work, stored.photon_settings);
    const std::optional<CacheEntryInfo> entry = ctx.cache.info(stored.id);
    const pm::CostBounds bounds = pm::cost_bounds();
    nlohmann::json j = {{"build_seconds", build.seconds},
                        {"build_bytes", build.peak_bytes},
                        {"map_bytes", build.map_bytes},
                        {"maps_ready", entry && entry->status == BuildStatus::ready},
                        {"frame_seconds", frame.cost.seconds},
                        {"cold_frame_seconds", frame.cost.cold_seconds},
                        {"samples_per_pixel", frame.cost.samples_per_pixel},
                        {"rmse", frame.cost.rmse},
                        {"calibrated", frame.calibrated},
                        {"bounds", {{"build_seconds", bounds.build_seconds},
                                    {"build_bytes", bounds.build_bytes},
                                    {"frame_seconds", bounds.frame_seconds},
                                    {"rmse", bounds.rmse}}},
                        {"limits", {{"max_build_bytes", cost_budgets(ctx.config).max_build_bytes},
                                    {"max_build_seconds", cost_budgets(ctx.config).max_build_seconds},
                                    {"max_frame_seconds", cost_budgets(ctx.config).max_frame_seconds}}}};
    return json_response(200, j.dump());
}

} // namespace

void register_frame_routes(Router& router, ServiceContext& ctx) {
    router.add("GET", "/v1/scenes/{id}/estimate", [&ctx](const HttpRequest& req) { return estimate_frame(ctx, req); });
    router.add("GET", "/v1/scenes/{id}/frame", [&ctx](const HttpRequest& req) {
        const StoredScene stored = require_scene(ctx, req.param("id"), req.tenant);
        const FrameQuery query = parse_frame_query(req.query, ctx.config.limits, true);
        ctx.tenants.take_frame(req.tenant);
        return serve_frame(ctx, stored, query, std::nullopt, req.tenant);
    });
}

} // namespace pmd
