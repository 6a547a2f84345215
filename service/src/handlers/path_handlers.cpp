// Camera paths: POST a path, GET it, GET its frames by index.
#include "frame_handlers.hpp"
#include "../api_error.hpp"

#include <photonmap/error.hpp>
#include <photonmap/json_scan.hpp>

#include <nlohmann/json.hpp>

#include <charconv>

namespace pmd {

namespace {

nlohmann::json path_json(const std::string& scene, const std::string& pid, const CameraPath& path) {
    return {{"id", pid}, {"scene", scene}, {"frames", path.poses.size()}, {"poses", to_json(path)}};
}

std::shared_ptr<const CameraPath> require_path(ServiceContext& ctx, const std::string& scene,
                                               const std::string& tenant, const std::string& pid) {
    std::shared_ptr<const CameraPath> path = ctx.paths.get(scene, tenant, pid);
    if (!path) throw ApiError(404, "not_found", "scene " + scene + " has no path '" + pid + "'");
    return path;
}

HttpResponse post_path(ServiceContext& ctx, const HttpRequest& req) {
    const StoredScene stored = require_scene(ctx, req.param("id"), req.tenant);
    const std::string type = req.header("content-type");
    if (!type.empty() && type.rfind("application/json", 0) != 0)
        throw ApiError(415, "unsupported_media_type", "Content-Type '" + type + "': send application/json");
    const pm::JsonLimits& limits = ctx.config.limits.json;
    if (const pm::JsonScan scan = pm::scan_json({reinterpret_cast<const unsigned char*>(req.body.data()), req.body.size()}, limits);
        scan.crossed != pm::JsonScan::Crossed::nothing)
        throw ApiError(400, "bad_request",
                       "camera path: JSON " + scan.message(limits) + " (" + json_limit_flag(scan.crossed) + ")");
    nlohmann::json body;
    try {
        body = nlohmann::json::parse(req.body);
    } catch (const nlohmann::json::exception& e) {
        throw ApiError(400, "bad_request", std::string("invalid JSON: ") + e.what());
    }
    CameraPath path;
    try {
        path = parse_camera_path(body, ctx.config.limits.max_path_frames);
    } catch (const PathError& e) {
        throw ApiError(400, "bad_request", e.what());
    }
    // Counted in the tenant's path quotas, checked and reserved at once;
    // posting a path it has already is free (the id is the content's hash).
    const auto [text, path_id] = PathStore::serialize(path);
    Tenants::Reservation quota;
    if (!ctx.paths.has(stored.id, req.tenant, path_id)) quota = ctx.tenants.reserve_path(req.tenant, text.size());
    const std::optional<std::string> pid = ctx.paths.put(stored.id, req.tenant, path);
    if (!pid) throw ApiError(404, "not_found", "scene " + stored.id + " was deleted");
    HttpResponse r = json_response(201, path_json(stored.id, *pid, path).dump());
    r.header("Location", "/v1/scenes/" + stored.id + "/paths/" + *pid);
    return r;
}

HttpResponse path_frame(ServiceContext& ctx, const HttpRequest& req) {
    const StoredScene stored = require_scene(ctx, req.param("id"), req.tenant);
    const std::shared_ptr<const CameraPath> path = require_path(ctx, stored.id, req.tenant, req.param("pid"));
    const std::string& text = req.param("i");
    std::size_t i = 0;
    const auto r = std::from_chars(text.data(), text.data() + text.size(), i);
    if (r.ec != std::errc() || r.ptr != text.data() + text.size())
        throw ApiError(400, "bad_request", "frame index '" + text + "' is not a non-negative integer");
    if (i >= path->poses.size())
        throw ApiError(404, "not_found", "frame " + text + " out of range (the path has " +
                                             std::to_string(path->poses.size()) + " frames)");
    const FrameQuery query = parse_frame_query(req.query, ctx.config.limits, false);
    ctx.tenants.take_frame(req.tenant);
    return serve_frame(ctx, stored, query, path->poses[i].camera(), req.tenant);
}

} // namespace

void register_path_routes(Router& router, ServiceContext& ctx) {
    router.add("POST", "/v1/scenes/{id}/paths", [&ctx](const HttpRequest& req) { return post_path(ctx, req); });
    router.add("GET", "/v1/scenes/{id}/paths/{pid}", [&ctx](const HttpRequest& req) {
        const StoredScene stored = require_scene(ctx, req.param("id"), req.tenant);
        const auto path = require_path(ctx, stored.id, req.tenant, req.param("pid"));
        return json_response(200, path_json(stored.id, req.param("pid"), *path).dump());
    });
    router.add("GET", "/v1/scenes/{id}/paths/{pid}/frames/{i}",
               [&ctx](const HttpRequest& req) { return path_frame(ctx, req); });
}

} // namespace pmd
