// GET /v1/scenes/{id}/frame: one frame from the cached photon maps. The same
// code serves the frames of camera paths (path_handlers.cpp).
#include "frame_handlers.hpp"
#include "../api_error.hpp"
#include "../camera_path.hpp"
#include "../connection_pool.hpp"
#include "../frame_job.hpp"
#include "../progressive_job.hpp"
#include "../request_cost.hpp"

#include <photonmap/error.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <future>
#include <memory>
#include <random>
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

namespace {

// What prepare_frame found out on the way to a frame job.
struct PreparedFrame {
    MapCache::Acquired acquired;
    FramePrediction predicted;
    bool cold = false;
    double predicted_s = 0.0;
};

// Everything before a frame is queued: the camera checked, the cost
// predicted and admitted (413) and charged (429), the build waited for, and
// `job` filled in. `query`'s stopping rules are those of pm::render.
PreparedFrame prepare_frame(ServiceContext& ctx, const StoredScene& stored, const FrameQuery& query,
                            const std::optional<pm::Camera>& path_camera, const std::string& tenant, FrameJob& job) {
    // Validate the camera before anything is built or queued.
    std::optional<pm::Camera> camera = path_camera ? path_camera : check_camera(stored, query.camera);
    if (!stored.corrupt.empty()) throw_corrupt(stored);
    // What the frame will cost, refused (413) or charged to the tenant's work
    // quota (429) before any build is waited for or any ray traced.
    PreparedFrame p;
    p.predicted = predict_frame(ctx, stored, query);
    if (p.predicted.known) {
        admit_frame(cost_budgets(ctx.config), p.predicted.cost, query.render);
        ctx.tenants.take_work(tenant, p.predicted.cost.seconds);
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
    p.acquired = acquire_assets(ctx, stored.id, wait_s, tenant);
    const AssetsPtr& assets = p.acquired.assets;
    p.cold = assets->frames_started.fetch_add(1) == 0;
    p.predicted_s = p.cold ? p.predicted.cost.cold_seconds : p.predicted.cost.seconds;

    // A scene camera comes from the loaded scene: exactly what the library
    // renders. So does a pose that only float rounding separates from one.
    if (camera) {
        const pm::Scene& scene = *assets->scene;
        const std::vector<pm::Camera> own = scene.cameras().empty() ? std::vector{scene.camera(0)} : scene.cameras();
        if (const auto i = matching_camera(own, *camera)) camera = own[*i];
    }
    job.camera = camera ? *camera : assets->scene->camera(std::get<SceneCamera>(query.camera).index);
    job.assets = assets;
    job.settings = query.render;
    job.layer = query.layer;
    job.format = query.format;
    job.exposure = query.exposure;
    job.tone = query.tone;
    job.aux_layers = query.aux_layers && query.format == ImageFormat::exr;
    job.scene_id = stored.id;
    job.region = query.region;
    job.target_error = query.target_error;
    job.time_budget = query.time_budget;
    job.predicted_seconds = p.predicted_s;
    job.enqueued = std::chrono::steady_clock::now(); // queue time starts after the build wait
    return p;
}

void submit_job(ServiceContext& ctx, RenderQueue::Job queued) {
    try {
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
}

} // namespace

HttpResponse serve_frame(ServiceContext& ctx, const StoredScene& stored, const FrameQuery& query,
                         const std::optional<pm::Camera>& path_camera, const std::string& tenant) {
    auto job = std::make_shared<FrameJob>();
    const PreparedFrame prepared = prepare_frame(ctx, stored, query, path_camera, tenant, *job);
    const MapCache::Acquired& acquired = prepared.acquired;
    const FramePrediction& predicted = prepared.predicted;
    const bool cold = prepared.cold;
    const double predicted_s = prepared.predicted_s;
    std::future<FrameResult> result = job->promise.get_future();

    RenderQueue::Job queued;
    queued.cancel = job->cancel;
    queued.tenant = tenant;
    queued.cost = job->first_slice_seconds();
    queued.remaining = predicted_s;
    queued.slice = [job] { return job->slice(); };
    submit_job(ctx, std::move(queued));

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

// "noise=…, photon_map=…" as frames carry it in X-Photonmap-Error-Parts.
std::string error_parts(const pm::ErrorEstimate& e) {
    char num[80];
    std::snprintf(num, sizeof num, "noise=%.6f, photon_map=%.6f", e.noise, e.photon_map);
    return num;
}

std::string fixed(double v, const char* format) {
    char num[48];
    std::snprintf(num, sizeof num, format, v);
    return num;
}

// One part of the multipart stream: its delimiter, headers and image.
std::string multipart_part(const std::string& boundary, const ProgressivePart& p) {
    std::string s = "--" + boundary + "\r\n";
    s += "Content-Type: " + p.content_type + "\r\n";
    s += "Content-Length: " + std::to_string(p.bytes.size()) + "\r\n";
    s += "X-Photonmap-Pass: " + std::to_string(p.pass) + "\r\n";
    s += "X-Photonmap-Error: " + fixed(p.error.rmse, "%.6f") + "\r\n";
    s += "X-Photonmap-Error-Parts: " + error_parts(p.error) + "\r\n";
    s += "X-Photonmap-Elapsed-Seconds: " + fixed(p.elapsed, "%.3f") + "\r\n";
    s += "X-Photonmap-Pass-Seconds: " + fixed(p.pass_seconds, "%.3f") + "\r\n";
    if (p.last) s += "X-Photonmap-Stopped-By: " + p.stopped_by + "\r\n";
    s += "\r\n";
    s += p.bytes;
    s += "\r\n";
    return s;
}

std::string random_boundary() {
    static thread_local std::mt19937_64 rng{std::random_device{}()};
    char buf[40];
    std::snprintf(buf, sizeof buf, "photonmap-%016llx", static_cast<unsigned long long>(rng()));
    return buf;
}

// Waits for the job's next part, polling the client every 100 ms, until
// `deadline`. nullopt: the job ended without one (its failure is rethrown by
// the caller), or the client left / the deadline passed (`gone` / `late`).
struct Waited {
    std::optional<ProgressivePart> part;
    bool gone = false, late = false;
};
Waited wait_part(ProgressiveJob& job, std::chrono::steady_clock::time_point deadline,
                 const std::function<bool()>& client_gone) {
    Waited w;
    for (;;) {
        w.part = job.next_part(std::chrono::milliseconds(100));
        if (w.part || job.done()) return w;
        if (client_gone()) {
            w.gone = true;
            return w;
        }
        if (std::chrono::steady_clock::now() >= deadline) {
            w.late = true;
            return w;
        }
    }
}

[[noreturn]] void throw_failure(ServiceContext& ctx, const ProgressiveJob& job) {
    try {
        if (const std::exception_ptr e = job.failure()) std::rethrow_exception(e);
        throw pm::Cancelled();
    } catch (const LayerAbsent& e) {
        throw ApiError(409, "conflict", e.what());
    } catch (const pm::Cancelled&) {
        ctx.metrics.renders_cancelled.inc();
        throw ApiError(503, "not_ready", "the render was cancelled (the server is shutting down)", {{"Retry-After", "1"}});
    }
}

// The queue's hold on a progressive job: when the queue lets go of it
// unrun (shutdown), the passes stop.
struct QueueHold {
    std::shared_ptr<ProgressiveJob> job;
    ~QueueHold() {
        if (job) job->dropped();
    }
};

// The stream's hold on it: when the body is never written (HEAD) or its
// writer is done, the passes end with it.
struct StreamHold {
    std::shared_ptr<ProgressiveJob> job;
    ~StreamHold() {
        if (job) job->abandon();
    }
};

// progressive=1 (a multipart/x-mixed-replace stream of refinements) and
// quality=converge (the last refinement alone): pm::render_progressive with
// each pass a turn in the render queue (progressive_job.hpp).
HttpResponse serve_progressive(ServiceContext& ctx, const StoredScene& stored, const FrameQuery& query,
                               const std::string& tenant) {
    auto job = std::make_shared<ProgressiveJob>();
    // Pass 1 is an ordinary frame at the query's settings: it is what is
    // predicted, admitted and charged up front; every later pass is charged
    // before it runs, at the seconds of the one before.
    FrameQuery first = query;
    first.target_error = 0.0;
    first.time_budget = 0.0;
    const PreparedFrame prepared = prepare_frame(ctx, stored, first, std::nullopt, tenant, job->frame);
    job->max_passes = query.max_passes;
    job->target_error = query.target_error;
    job->time_budget = query.time_budget;
    job->stream = query.progressive;
    // A converged frame is one response: it must end within the request timeout.
    if (!query.progressive) job->time_budget = std::min(job->time_budget, 0.8 * ctx.config.request_timeout);
    job->charge = [&ctx, tenant](double seconds) {
        try {
            ctx.tenants.take_work(tenant, seconds);
            return true;
        } catch (const ApiError&) {
            return false;
        }
    };
    job->pass_done = [&ctx] { ctx.metrics.progressive_passes.inc(); };

    RenderQueue::Job queued;
    queued.cancel = job->frame.cancel;
    queued.tenant = tenant;
    queued.cost = prepared.predicted_s;
    queued.remaining = std::max(prepared.predicted_s, job->time_budget);
    auto hold = std::make_shared<QueueHold>();
    hold->job = job;
    queued.slice = [hold] { return hold->job->slice(); };
    submit_job(ctx, std::move(queued));
    hold.reset();
    (query.progressive ? ctx.metrics.progressive_streams : ctx.metrics.progressive_converged).inc();

    // Until the first part (or, converging, the last) the answer can still be
    // an error status; the client leaving meanwhile frees the worker too.
    const auto t0 = std::chrono::steady_clock::now();
    const auto timeout = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(ctx.config.request_timeout));
    const std::function<bool()> gone = [] { return ConnectionPool::peer_gone(); };
    Waited w = wait_part(*job, t0 + timeout, gone);
    while (!query.progressive && w.part && !w.part->last) w = wait_part(*job, t0 + timeout, gone);
    if (w.gone || w.late) {
        job->abandon();
        if (w.gone) {
            ctx.metrics.progressive_abandoned.inc();
            throw ApiError(499, "client_closed", "the client closed the connection");
        }
        ctx.metrics.renders_cancelled.inc();
        throw ApiError(503, "timeout", "the first pass took longer than the request timeout of " +
                                           ms(ctx.config.request_timeout) + " ms",
                       {{"Retry-After", "5"}});
    }
    if (!w.part) throw_failure(ctx, *job);

    HttpResponse r;
    r.status = 200;
    r.header("X-Photonmap-Cache", prepared.acquired.hit ? "hit" : "miss");
    r.header("X-Photonmap-Scene", stored.id);
    r.header("X-Photonmap-Layers", w.part->layers);
    r.header("X-Photonmap-Time-Budget", fixed(job->time_budget, "%.3f"));
    if (prepared.predicted.known) r.header("X-Photonmap-Predicted-Seconds", fixed(prepared.predicted_s, "%.4f"));
    if (query.region)
        r.header("X-Photonmap-Region", std::to_string(query.region->x0) + "," + std::to_string(query.region->y0) + "," +
                                           std::to_string(query.region->x1) + "," + std::to_string(query.region->y1));
    if (!query.progressive) {
        ctx.metrics.frames_rendered.inc();
        const ProgressivePart& p = *w.part;
        r.content_type = p.content_type;
        r.header("X-Photonmap-Error", fixed(p.error.rmse, "%.6f"));
        r.header("X-Photonmap-Error-Parts", error_parts(p.error));
        r.header("X-Photonmap-Stopped-By", p.stopped_by);
        r.header("X-Photonmap-Passes", std::to_string(p.pass));
        r.header("X-Photonmap-Elapsed-Seconds", fixed(p.elapsed, "%.3f"));
        r.body = std::move(w.part->bytes);
        return r;
    }

    const std::string boundary = random_boundary();
    r.content_type = "multipart/x-mixed-replace; boundary=" + boundary;
    r.header("Cache-Control", "no-store");
    // The stream's end: the time budget, plus the request timeout for a pass
    // that started just before it ended (or a long wait for the queue).
    const auto deadline = t0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                   std::chrono::duration<double>(job->time_budget)) + timeout;
    auto held = std::make_shared<StreamHold>();
    held->job = job;
    r.stream = [&ctx, held, boundary, deadline, first_part = std::move(*w.part)](StreamWriter& out) {
        ProgressiveJob* job = held->job.get();
        bool ok = out.write(multipart_part(boundary, first_part));
        bool last = first_part.last;
        while (ok && !last) {
            Waited next = wait_part(*job, deadline, out.client_gone);
            if (next.gone || next.late) {
                ok = !next.gone;
                break;
            }
            if (!next.part) break; // cancelled (shutdown): the stream ends here
            ok = out.write(multipart_part(boundary, *next.part));
            last = next.part->last;
        }
        if (!ok) {
            // The client is gone: free the worker now, not after the time budget.
            job->abandon();
            ctx.metrics.progressive_abandoned.inc();
            return;
        }
        job->abandon(); // past the deadline, or already finished: joins the passes' thread
        out.write("--" + boundary + "--\r\n");
    };
    return r;
}

} // namespace

void register_frame_routes(Router& router, ServiceContext& ctx) {
    router.add("GET", "/v1/scenes/{id}/estimate", [&ctx](const HttpRequest& req) { return estimate_frame(ctx, req); });
    router.add("GET", "/v1/scenes/{id}/frame", [&ctx](const HttpRequest& req) {
        const StoredScene stored = require_scene(ctx, req.param("id"), req.tenant);
        const FrameQuery query = parse_frame_query(req.query, ctx.config.limits, true);
        ctx.tenants.take_frame(req.tenant);
        if (query.progressive || query.converge) return serve_progressive(ctx, stored, query, req.tenant);
        return serve_frame(ctx, stored, query, std::nullopt, req.tenant);
    });
}

} // namespace pmd
