// photonmapd: the HTTP render service. Wires the parts together, prints the
// bound address, and shuts down cleanly on SIGTERM/SIGINT: stop accepting,
// cancel builds and renders in flight, let open requests answer, exit 0.
#include "handlers/service_context.hpp"
#include "auth_tokens.hpp"
#include "http_server.hpp"
#include "map_cache.hpp"
#include "metrics.hpp"
#include "path_store.hpp"
#include "render_queue.hpp"
#include "request_cost.hpp"
#include "router.hpp"
#include "scene_builder.hpp"
#include "scene_store.hpp"
#include "service_config.hpp"
#include "web_dir.hpp"

#include <photonmap/version.hpp>

#include <atomic>
#include <malloc.h>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <exception>
#include <mutex>
#include <optional>
#include <pthread.h>
#include <thread>

namespace {

#ifndef PHOTONMAP_DEFAULT_WEB_DIR
#define PHOTONMAP_DEFAULT_WEB_DIR ""
#endif

bool is_loopback(const std::string& host) {
    return host == "localhost" || host == "::1" || host.rfind("127.", 0) == 0;
}

std::string human_bytes(std::size_t b) {
    char buf[32];
    if (b >= (std::size_t(1) << 30)) std::snprintf(buf, sizeof buf, "%.1f GiB", double(b) / double(1 << 30));
    else std::snprintf(buf, sizeof buf, "%.1f MiB", double(b) / double(1 << 20));
    return buf;
}

// SIGTERM with --drain-seconds: report not-ready, keep serving while frames
// queued, rendering or waiting for a build finish, then return. Stays at
// least one second (a proxy's health-check interval) so that the proxy takes
// the replica out before its listener closes; a second signal ends it early.
void drain(double seconds, const sigset_t& signals, std::atomic<bool>& draining, const pmd::MapCache& cache,
           const pmd::RenderQueue& renders) {
    using Clock = std::chrono::steady_clock;
    draining = true;
    std::fprintf(stderr, "photonmapd: SIGTERM received, draining (up to %.0f s): /healthz answers 503\n", seconds);
    const auto t0 = Clock::now();
    const auto deadline = t0 + std::chrono::duration<double>(seconds);
    const auto earliest = t0 + std::chrono::duration<double>(std::min(1.0, seconds));
    const timespec tick{0, 50'000'000};
    while (Clock::now() < deadline) {
        if (sigtimedwait(&signals, nullptr, &tick) > 0) break; // asked again: stop now
        const bool idle = renders.waiting() == 0 && renders.running() == 0 && cache.builds_in_progress() == 0;
        if (idle && Clock::now() >= earliest) break;
    }
    std::fprintf(stderr, "photonmapd: drained after %.1f s\n", std::chrono::duration<double>(Clock::now() - t0).count());
}

// glibc's allocator, tuned for a server whose large blocks (request bodies,
// photon arrays, images) come and go on many threads: blocks of 1 MiB and more
// are mmapped and returned to the system when freed (the default threshold
// grows to the largest block freed, after which such blocks stay in the heap),
// and at most 4 arenas are kept (one per thread by default: each of the 128
// connection threads could retain a 64 MiB body; tests/service/test_soak.py
// and test_memory_retention.py hold RSS to a budget).
void tune_allocator() {
    mallopt(M_MMAP_THRESHOLD, 1 << 20);
    mallopt(M_ARENA_MAX, 4);
}

int run(pmd::ServiceConfig config) {
    using namespace pmd;
    tune_allocator();
    // Block the shutdown signals in every thread; main waits for them below.
    sigset_t signals;
    sigemptyset(&signals);
    sigaddset(&signals, SIGTERM);
    sigaddset(&signals, SIGINT);
    pthread_sigmask(SIG_BLOCK, &signals, nullptr);
    std::signal(SIGPIPE, SIG_IGN);

    set_cost_scale(config.cost_scale);
    Metrics metrics;
    SceneStore scenes(config.data_dir);
    for (const std::string& w : scenes.startup_warnings()) std::fprintf(stderr, "photonmapd: warning: %s\n", w.c_str());
    PathStore paths(scenes);
    MapCache::Options cache_options;
    cache_options.budget_bytes = config.cache_bytes;
    cache_options.build_threads = config.build_threads;
    // Each build's predicted cost, from the work profile stored at upload.
    cache_options.predict = [&scenes](const std::string& id) {
        MapCache::Ticket t;
        if (const std::optional<StoredScene> s = scenes.get(id))
            if (const std::optional<pm::WorkProfile> work = stored_work(*s)) {
                const pm::BuildCost c = predict_build(*work, s->photon_settings);
                t.seconds = c.seconds;
                t.peak_bytes = c.peak_bytes;
            }
        return t;
    };
    cache_options.free_memory = [] { return available_memory_bytes(); };
    MapCache cache(cache_options, make_scene_builder(scenes, metrics, {}, config.limits.max_texture_bytes), metrics);
    RenderQueue renders(config.render_threads, config.queue_length);

    metrics.add_gauge("photonmap_cache_bytes", "Bytes of scenes and photon maps held in memory",
                      [&] { return double(cache.bytes()); });
    metrics.add_gauge("photonmap_cache_budget_bytes", "The cache's byte budget", [&] { return double(cache.budget()); });
    metrics.add_gauge("photonmap_cache_entries", "Scenes in the cache (any status)", [&] { return double(cache.entries()); });
    metrics.add_gauge("photonmap_builds_in_progress", "Builds running now", [&] { return double(cache.builds_in_progress()); });
    metrics.add_gauge("photonmap_render_queue_waiting", "Frames waiting for a render worker", [&] { return double(renders.waiting()); });
    metrics.add_gauge("photonmap_renders_running", "Frames being rendered now", [&] { return double(renders.running()); });
    // The allocator's view (glibc mallinfo2), beside RSS: bytes in use by the
    // program, and bytes freed but still held by malloc (retention, not leaks).
    metrics.add_gauge("photonmap_malloc_in_use_bytes", "Heap bytes allocated and not freed (mallinfo2 uordblks + hblkhd)",
                      [] { const struct mallinfo2 m = mallinfo2(); return double(m.uordblks + m.hblkhd); });
    metrics.add_gauge("photonmap_malloc_free_held_bytes", "Heap bytes freed but kept by malloc (mallinfo2 fordblks)",
                      [] { return double(mallinfo2().fordblks); });
    metrics.add_gauge("photonmap_scenes_stored", "Scenes in the data directory", [&] { return double(scenes.size()); });

    Router router(&metrics);
    std::atomic<bool> draining{false};
    SceneLoader loader(1, 16);
    Tenants tenants(scenes, cache, config.quotas);
    CostCalibration costs;
    ServiceContext ctx{config, scenes, paths, cache, renders, metrics, loader, tenants, costs, &draining};
    metrics.add_gauge("photonmap_queued_work_seconds",
                      "Predicted seconds of the builds and frames queued and running (the cost model's)",
                      [&] { return cache.queued_work_seconds() + renders.queued_work_seconds(); });
    metrics.add_gauge("photonmap_scene_loads_total", "Uploads loaded (validation, geometry, BVH, analysis); identical POSTs racing share one",
                      [&] { return double(loader.loads()); });
    register_routes(router, ctx);

    HttpServerOptions http;
    http.host = config.host;
    http.port = config.port;
    http.threads = config.http_threads;
    http.max_body_bytes = config.limits.max_body_bytes;
    http.max_bodies_in_flight = config.max_bodies_in_flight;
    http.metrics_token = config.metrics_token;
    http.io_timeout_s = config.request_timeout;
    http.keep_alive_timeout_s = config.keep_alive_timeout;
    http.head_timeout_s = config.head_timeout;
    http.cors_origins = config.cors_origins;
    std::optional<AuthTokens> tokens;
    if (!config.auth_tokens.empty()) {
        tokens = AuthTokens::load(config.auth_tokens);
        http.authenticate = [&tokens](const std::string& token) { return tokens->tenant(token); };
        std::fprintf(stderr, "photonmapd: %zu bearer token(s) from %s; every request but /healthz needs one\n",
                     tokens->size(), config.auth_tokens.string().c_str());
    } else if (!is_loopback(config.host)) {
        std::fprintf(stderr,
                     "photonmapd: WARNING: listening on %s without --auth-tokens: ANYONE who can reach this\n"
                     "photonmapd: WARNING: address can upload, render and delete every scene. Give tokens, or\n"
                     "photonmapd: WARNING: bind 127.0.0.1 behind a proxy that authenticates (service/README.md).\n",
                     config.host.c_str());
    }
    http.web_dir = config.web_dir;
    if (config.log_requests) {
        static std::mutex log_mutex;
        http.access_log = [](const std::string& method, const std::string& path, int status, std::size_t bytes) {
            std::lock_guard lock(log_mutex);
            std::fprintf(stderr, "photonmapd: %s %s -> %d (%zu bytes)\n", method.c_str(), path.c_str(), status, bytes);
        };
    }
    HttpServer server(http, router);
    metrics.add_gauge("photonmap_http_connections_open", "Connections accepted and not yet closed",
                      [&] { return double(server.connection_stats().open); });
    metrics.add_gauge("photonmap_http_head_timeouts_total", "Connections closed for not sending a request head in time",
                      [&] { return double(server.connection_stats().head_timeouts); });
    metrics.add_gauge("photonmap_http_head_overflows_total", "Connections closed for a request head over 64 KiB",
                      [&] { return double(server.connection_stats().head_overflows); });
    metrics.add_gauge("photonmap_http_evictions_total", "Connections waiting for a head closed to make room",
                      [&] { return double(server.connection_stats().evictions); });
    const int port = server.bind();

    std::fprintf(stderr,
                 "photonmapd %s: data dir %s (%zu scenes), cache budget %s, %d render worker(s), queue %zu, "
                 "%d HTTP threads, %d build thread(s)\n",
                 pm::kVersion, config.data_dir.string().c_str(), scenes.size(), human_bytes(config.cache_bytes).c_str(),
                 config.render_threads, config.queue_length, config.http_threads, config.build_threads);
    std::fprintf(stderr,
                 "photonmapd: limits: body %s, %llu pixels, %d spp, %llu photons, wait %.0f s, timeout %.0f s; web %s\n",
                 human_bytes(config.limits.max_body_bytes).c_str(), (unsigned long long)config.limits.max_pixels,
                 config.limits.max_spp, (unsigned long long)config.limits.max_photons, config.limits.max_wait_seconds,
                 config.request_timeout, config.web_dir.empty() ? "off" : config.web_dir.string().c_str());
    std::printf("listening on http://%s:%d\n", config.host.c_str(), port);
    std::fflush(stdout);

    const pthread_t main_thread = pthread_self();
    std::atomic<bool> served{false};
    std::thread serving([&] {
        server.serve();
        served = true;
        pthread_kill(main_thread, SIGTERM); // serve() ended by itself: shut down too
    });

    int sig = 0;
    sigwait(&signals, &sig);
    if (sig == SIGTERM && config.drain_seconds > 0.0 && !served) drain(config.drain_seconds, signals, draining, cache, renders);
    std::fprintf(stderr, "photonmapd: %s received, shutting down\n", sig == SIGINT ? "SIGINT" : "SIGTERM");
    server.stop();      // no new connections
    cache.shutdown();   // cancel builds; frames waiting for them answer 503
    renders.shutdown(); // cancel renders; their requests answer 503
    loader.shutdown();  // loads in progress finish; new ones are refused
    // A signal that came before the listener was up found nothing to stop.
    while (!served) {
        server.stop();
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    serving.join();     // open requests have answered
    std::fprintf(stderr, "photonmapd: stopped\n");
    return 0;
}

} // namespace

int main(int argc, char** argv) {
    pmd::ServiceConfig config;
    config.web_dir = pmd::default_web_dir();
    try {
        if (!pmd::parse_command_line(argc, argv, config)) return 0;
    } catch (const pmd::UsageError& e) {
        std::fprintf(stderr, "photonmapd: %s\n", e.what());
        return 64;
    }
    try {
        return run(std::move(config));
    } catch (const std::exception& e) {
        std::fprintf(stderr, "photonmapd: %s\n", e.what());
        return 1;
    }
}
