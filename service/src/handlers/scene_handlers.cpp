// POST/GET/DELETE /v1/scenes: uploads, their status, their removal.
#include "service_context.hpp"
#include "../api_error.hpp"
#include "../content_hash.hpp"
#include "../gltf_precheck.hpp"
#include "../query_params.hpp"
#include "../request_cost.hpp"
#include "../scene_builder.hpp"
#include "../scene_resource.hpp"

#include <photonmap/error.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <map>

namespace pmd {

namespace {

std::string now_iso8601() {
    const auto now = std::chrono::system_clock::now();
    const std::time_t t = std::chrono::system_clock::to_time_t(now);
    const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
    std::tm tm{};
    gmtime_r(&t, &tm);
    char buf[40];
    std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
    char out[48];
    std::snprintf(out, sizeof out, "%s.%03dZ", buf, int(ms));
    return out;
}

// The scene as `tenant` sees it: its own name and created time, and while the
// build shown to it runs, that build (queued, then in progress) in place of
// the shared maps' status and record.
nlohmann::json resource_of(ServiceContext& ctx, const StoredScene& s, const std::string& tenant,
                           bool just_uploaded = false) {
    StoredScene shown = s;
    std::optional<CacheEntryInfo> entry = ctx.cache.info(s.id);
    std::optional<BuildRecord> record = ctx.cache.record(s.id);
    if (const std::optional<OwnerRecord> own = ctx.tenants.record(s.id, tenant)) {
        if (!own->created.empty()) {
            shown.name = own->name;
            shown.created = own->created;
        }
        const std::int64_t now = now_ms();
        if (just_uploaded && !ctx.config.build_on_upload && own->shown_until_ms > now) {
            // --no-build-on-upload: a fresh upload is only stored.
            entry.reset();
            record.reset();
        } else if (own->shown_until_ms > now && entry && entry->status != BuildStatus::failed) {
            CacheEntryInfo view;
            const double span = double(std::max<std::int64_t>(1, own->shown_until_ms - own->shown_from_ms));
            const double done = double(now - own->shown_from_ms) / span;
            view.status = just_uploaded || done <= 0.0 ? BuildStatus::queued : BuildStatus::building;
            view.progress = just_uploaded ? 0.0 : std::clamp(done, 0.0, 0.99);
            // The phases a build from a loaded upload goes through, in order.
            view.phase = view.status == BuildStatus::queued ? "queued"
                         : view.progress < 1.0 / 3.0        ? "global photons"
                         : view.progress < 2.0 / 3.0        ? "irradiance precompute"
                                                            : "caustic photons";
            entry = view;
            record.reset();
        }
    }
    return scene_resource(shown, entry, record);
}

// How long the build shown to a tenant that uploads a scene whose maps are
// already built (or being built) takes: as long as the real one did, or as
// the cost model predicts while it runs.
std::int64_t shown_build_ms(ServiceContext& ctx, const StoredScene& s) {
    double seconds = 0.0;
    if (const std::optional<BuildRecord> record = ctx.cache.record(s.id)) seconds = record->seconds;
    else if (const std::optional<pm::WorkProfile> work = stored_work(s))
        seconds = pm::estimate_build(*work, s.photon_settings).seconds;
    return std::max<std::int64_t>(1, std::llround(seconds * 1000.0));
}

HttpResponse post_scene(ServiceContext& ctx, const HttpRequest& req) {
    const Limits& limits = ctx.config.limits;
    const std::string type = req.header("content-type");
    if (!is_scene_media_type(type))
        throw ApiError(415, "unsupported_media_type",
                       "Content-Type '" + type + "': send model/gltf-binary (GLB) or model/gltf+json (glTF)");
    // The HTTP layer stops reading at the limit; this is a second line.
    if (req.body.size() > limits.max_body_bytes)
        throw ApiError(413, "payload_too_large",
                       "body of " + std::to_string(req.body.size()) + " bytes exceeds the limit of " +
                           std::to_string(limits.max_body_bytes) + " (--max-body-bytes)");
    const pm::PhotonSettings settings = parse_photon_query(req.query, limits);
    const std::string name = parse_scene_name(req.query); // the caller's own name for the scene
    const SceneLighting lighting = parse_lighting_query(req.query); // environment=, default_light=
    const std::span<const unsigned char> bytes(reinterpret_cast<const unsigned char*>(req.body.data()), req.body.size());

    // Refuse what would cost too much to parse or to load (JSON shape,
    // triangles after instancing) before the library builds anything; the
    // input read here is what loads below (its JSON is parsed once).
    const pm::LoadOptions options = upload_options("upload", lighting, limits.json, limits.max_texture_bytes);
    const auto input = std::make_shared<pm::GltfInput>(read_upload(bytes, type, options, limits));
    const bool is_glb = input->is_glb();
    const std::string id = scene_id(bytes, settings, lighting_key(lighting));

    const std::optional<StoredScene> known = ctx.scenes.get(id);
    // Quotas of the caller (stored once for all tenants, counted for each).
    const bool new_for_tenant = !known || !ctx.tenants.owns(id, req.tenant);
    const std::optional<CacheEntryInfo> entry = ctx.cache.info(id);
    const bool queues_build = ctx.config.build_on_upload && (!entry || entry->status == BuildStatus::failed);
    // A tenant new to a scene another holds is shown a build of its own: it
    // counts in its build quota and work as the real one would.
    const bool shown_build = ctx.config.build_on_upload && new_for_tenant && !queues_build && known &&
                             !req.tenant.empty();
    const bool charges_build = queues_build || shown_build;
    Tenants::Reservation quota = ctx.tenants.reserve_upload(req.tenant, bytes.size(), new_for_tenant, charges_build);

    OwnerRecord owner;
    owner.tenant = req.tenant;
    owner.name = name;
    owner.created = now_iso8601();

    int status = 200;
    // A corrupt stored copy is rewritten from these bytes (they hash to the
    // id). A tenant new to the id is answered as a fresh upload is, after the
    // same work: the upload is loaded whether or not another tenant holds it.
    if (!known || !known->corrupt.empty() || new_for_tenant) {
        // Off the HTTP thread, once per id: identical POSTs racing share one load.
        bool joined = false;
        std::shared_ptr<const pm::Scene> scene;
        try {
            scene = ctx.loader.load(id, [input, options] { return pm::Scene::load(std::move(*input), options); },
                                    &joined);
        } catch (const LoaderBusy& e) {
            throw ApiError(503, "busy", std::string(e.what()) + "; retry later", {{"Retry-After", "2"}});
        } catch (const pm::Cancelled&) {
            throw ApiError(503, "not_ready", "the server is shutting down", {{"Retry-After", "1"}});
        } catch (const pm::TextureBudgetError& e) {
            throw ApiError(422, "invalid_scene", std::string(e.what()) + " (--max-texture-bytes)");
        } catch (const pm::SceneError& e) {
            // curl or the viewer sent a .gltf whose buffers or images are files beside it.
            if (!is_glb && names_external_files(bytes))
                throw ApiError(422, "invalid_scene",
                               std::string(e.what()) +
                                   "; this .gltf names separate files, which an upload cannot carry: pack them "
                                   "into one GLB first (`photonmap-client upload FILE.gltf` does) or export a GLB");
            throw;
        }
        // What the build will cost, from a pilot trace: refused (413) before
        // anything is stored when it cannot fit the budgets.
        const pm::WorkProfile work = pm::profile_work(*scene, settings);
        const pm::BuildCost predicted = predict_build(work, settings);
        admit_build(cost_budgets(ctx.config), predicted);
        if (charges_build) ctx.tenants.take_work(req.tenant, predicted.seconds);
        StoredScene stored;
        stored.id = id;
        stored.photon_settings = settings;
        stored.lighting = lighting;
        stored.summary = summarize(*scene);
        stored.summary["work"] = work_json(work);
        stored.upload_bytes = bytes.size();
        stored.created = owner.created;
        stored.name = name;
        // The owners file goes inside the scene's atomic rename: a full disk
        // leaves either the whole scene or nothing.
        std::map<std::string, std::string> attachments;
        if (!req.tenant.empty()) attachments.emplace("owners", Tenants::owners_text(owner));
        const bool created = ctx.scenes.put(stored, bytes, known ? std::map<std::string, std::string>{} : attachments);
        if (created) {
            status = 202;
            ctx.metrics.scenes_uploaded.inc();
            if (known) ctx.cache.erase(id); // a failed build of the corrupt copy
        }
        if (ctx.config.build_on_upload) ctx.cache.ensure(id, created ? scene : nullptr, req.tenant);
    } else {
        if (const std::optional<pm::WorkProfile> work = stored_work(*known)) {
            const pm::BuildCost predicted = predict_build(*work, settings);
            admit_build(cost_budgets(ctx.config), predicted);
            if (queues_build) ctx.tenants.take_work(req.tenant, predicted.seconds);
        }
        if (ctx.config.build_on_upload) ctx.cache.ensure(id, nullptr, req.tenant); // maps evicted or lost in a restart
    }
    const std::optional<StoredScene> stored = ctx.scenes.get(id);
    if (!stored) throw ApiError(409, "conflict", "scene " + id + " was deleted while being uploaded");
    if (new_for_tenant && !req.tenant.empty()) {
        // The build this tenant is shown: none when its upload queued the real one.
        const std::optional<CacheEntryInfo> now = ctx.cache.info(id);
        const bool real = queues_build || !now || now->status == BuildStatus::failed;
        if (!real) {
            owner.shown_from_ms = now_ms();
            owner.shown_until_ms = owner.shown_from_ms + shown_build_ms(ctx, *stored);
        }
        // New to this tenant: 202 as for a fresh upload (already an owner
        // when the store wrote it with the scene, or when an identical
        // upload of the same tenant raced this one and won).
        if (ctx.tenants.add_owner(id, owner)) status = 202;
    }
    quota.release(); // stored and owned: usage() counts it from here
    HttpResponse r = json_response(status, resource_of(ctx, *stored, req.tenant, new_for_tenant).dump());
    r.header("Location", "/v1/scenes/" + id);
    return r;
}

} // namespace

StoredScene require_scene(ServiceContext& ctx, const std::string& id, const std::string& tenant) {
    // Another tenant's id and an unknown one take the same work to refuse:
    // one stat for the scene, one for its owners, and nothing copied.
    const bool exists = ctx.scenes.contains(id);
    const bool owned = is_valid_id(id) && ctx.tenants.owns(id, tenant);
    if (exists && !owned) throw ApiError(404, "not_found", "no scene with id '" + id + "'");
    std::optional<StoredScene> s = exists ? ctx.scenes.get(id) : std::nullopt;
    if (!s) {
        if (is_valid_id(id)) ctx.cache.erase(id); // maps of a scene another replica deleted
        throw ApiError(404, "not_found", "no scene with id '" + id + "'");
    }
    return *s;
}

void register_scene_routes(Router& router, ServiceContext& ctx) {
    router.add("POST", "/v1/scenes", [&ctx](const HttpRequest& req) { return post_scene(ctx, req); });

    router.add("GET", "/v1/scenes", [&ctx](const HttpRequest& req) {
        nlohmann::json list = nlohmann::json::array();
        for (const StoredScene& s : ctx.tenants.visible(req.tenant)) list.push_back(resource_of(ctx, s, req.tenant));
        return json_response(200, nlohmann::json{{"scenes", list}}.dump());
    });

    // Asking for one scene counts as using it: maps evicted or lost in a
    // restart are rebuilt in the background, so a client polling for "ready"
    // gets there. The listing above only reports.
    router.add("GET", "/v1/scenes/{id}", [&ctx](const HttpRequest& req) {
        const StoredScene stored = require_scene(ctx, req.param("id"), req.tenant);
        if (stored.corrupt.empty() && !ctx.cache.info(stored.id)) ctx.cache.ensure(stored.id, nullptr, req.tenant);
        return json_response(200, resource_of(ctx, stored, req.tenant).dump());
    });

    router.add("DELETE", "/v1/scenes/{id}", [&ctx](const HttpRequest& req) {
        const std::string id = require_scene(ctx, req.param("id"), req.tenant).id;
        HttpResponse r;
        r.status = 204;
        // Other tenants that uploaded the same bytes keep the scene.
        if (!ctx.tenants.remove_owner(id, req.tenant)) return r;
        ctx.scenes.remove(id);
        ctx.cache.erase(id); // renders in flight keep their own hold on the maps
        ctx.paths.forget_scene(id);
        return r;
    });
}

} // namespace pmd
