// GET /healthz and GET /metrics.
#include "service_context.hpp"

#include <photonmap/version.hpp>

#include <nlohmann/json.hpp>

namespace pmd {

void register_ops_routes(Router& router, ServiceContext& ctx) {
    // 200 "ok"; 200 "degraded" with the problems when the data directory
    // cannot be written (frames of stored scenes still work, uploads get 507);
    // 503 "draining" after SIGTERM, so a proxy's check takes the replica out.
    // The status alone for anyone (a load balancer's probe needs no more);
    // the details, global figures of every tenant, with the operator's token.
    router.add("GET", "/healthz", [&ctx](const HttpRequest& req) {
        const bool draining = ctx.draining && ctx.draining->load();
        const std::string store_problem = ctx.scenes.write_problem();
        nlohmann::json problems = nlohmann::json::array();
        if (!store_problem.empty()) problems.push_back(store_problem);
        const char* status = draining ? "draining" : store_problem.empty() ? "ok" : "degraded";
        if (!req.operator_access) return json_response(draining ? 503 : 200, nlohmann::json{{"status", status}}.dump());
        const nlohmann::json body = {{"status", status},
                                     {"problems", problems},
                                     {"version", pm::kVersion},
                                     {"scenes", ctx.scenes.size()},
                                     {"cache_bytes", ctx.cache.bytes()},
                                     {"cache_budget_bytes", ctx.cache.budget()},
                                     {"builds_in_progress", ctx.cache.builds_in_progress()},
                                     {"renders_running", ctx.renders.running()},
                                     {"renders_waiting", ctx.renders.waiting()}};
        return json_response(draining ? 503 : 200, body.dump());
    });
    router.add("GET", "/metrics", [&ctx](const HttpRequest&) {
        HttpResponse r;
        r.content_type = "text/plain; version=0.0.4; charset=utf-8";
        r.body = ctx.metrics.prometheus_text();
        return r;
    });
}

} // namespace pmd
