// GET /healthz and GET /metrics.
#include "service_context.hpp"

#include <photonmap/version.hpp>

#include <nlohmann/json.hpp>

namespace pmd {

void register_ops_routes(Router& router, ServiceContext& ctx) {
    router.add("GET", "/healthz", [&ctx](const HttpRequest&) {
        const nlohmann::json body = {{"status", "ok"},
                                     {"version", pm::kVersion},
                                     {"scenes", ctx.scenes.size()},
                                     {"cache_bytes", ctx.cache.bytes()},
                                     {"cache_budget_bytes", ctx.cache.budget()},
                                     {"builds_in_progress", ctx.cache.builds_in_progress()},
                                     {"renders_running", ctx.renders.running()},
                                     {"renders_waiting", ctx.renders.waiting()}};
        return json_response(200, body.dump());
    });
    router.add("GET", "/metrics", [&ctx](const HttpRequest&) {
        HttpResponse r;
        r.content_type = "text/plain; version=0.0.4; charset=utf-8";
        r.body = ctx.metrics.prometheus_text();
        return r;
    });
}

} // namespace pmd
