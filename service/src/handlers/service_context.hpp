#pragma once
// What the handlers work with: references to the service's parts, each owned
// by main. Handlers hold no state of their own.
#include "../map_cache.hpp"
#include "../metrics.hpp"
#include "../path_store.hpp"
#include "../request_cost.hpp"
#include "../render_queue.hpp"
#include "../router.hpp"
#include "../scene_loader.hpp"
#include "../scene_store.hpp"
#include "../tenants.hpp"
#include "../service_config.hpp"

#include <atomic>

namespace pmd {

struct ServiceContext {
    const ServiceConfig& config;
    SceneStore& scenes;
    PathStore& paths;
    MapCache& cache;
    RenderQueue& renders;
    Metrics& metrics;
    SceneLoader& loader; // uploads load here, once per id, however many race
    Tenants& tenants;    // who sees which scene, quotas
    CostCalibration& costs; // frame predictions calibrated by each scene's frames
    // Set by main on SIGTERM with --drain-seconds: /healthz answers 503 so that
    // proxies and Kubernetes stop sending new work.
    const std::atomic<bool>* draining = nullptr;
};

// Each registers its group of routes (docs/api.md).
void register_scene_routes(Router& router, ServiceContext& ctx);
void register_frame_routes(Router& router, ServiceContext& ctx);
void register_path_routes(Router& router, ServiceContext& ctx);
void register_ops_routes(Router& router, ServiceContext& ctx);

inline void register_routes(Router& router, ServiceContext& ctx) {
    register_scene_routes(router, ctx);
    register_frame_routes(router, ctx);
    register_path_routes(router, ctx);
    register_ops_routes(router, ctx);
}

// The stored scene or a 404 ApiError (also when `tenant` does not own it).
StoredScene require_scene(ServiceContext& ctx, const std::string& id, const std::string& tenant);

} // namespace pmd
