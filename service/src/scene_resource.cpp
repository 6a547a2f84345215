#include "scene_resource.hpp"
#include "request_cost.hpp"

#include <photonmap/effects.hpp>
#include <photonmap/layers.hpp>
#include <photonmap/settings_io.hpp>

namespace pmd {

namespace {

nlohmann::json decision(const pm::EffectDecision& d) { return {{"enabled", d.enabled}, {"reason", d.reason}}; }

nlohmann::json vec(const glm::vec3& v) { return nlohmann::json::array({v.x, v.y, v.z}); }

// The library's layer table, so clients (the web viewer) need no list of their own.
nlohmann::json layer_catalog() {
    nlohmann::json out = nlohmann::json::array();
    for (const pm::LayerInfo& l : pm::kLayers)
        out.push_back({{"name", std::string(l.name)},
                       {"description", std::string(l.description)},
                       {"in_combined", l.in_combined},
                       {"source", pm::to_string(l.source)}});
    return out;
}

// The scene's decisions (as stored at upload) with each effect's row of the
// library's table: what it is, the work it costs and the layers it can give.
nlohmann::json effects_with_table(nlohmann::json effects) {
    if (!effects.is_object()) return nlohmann::json::object();
    for (const pm::EffectInfo& e : pm::kEffects) {
        const auto it = effects.find(std::string(e.name));
        if (it == effects.end() || !it->is_object()) continue;
        nlohmann::json layers = nlohmann::json::array();
        for (const pm::Layer l : pm::effect_layers(e)) layers.push_back(pm::to_string(l));
        (*it)["description"] = std::string(e.description);
        (*it)["work"] = std::string(e.work);
        (*it)["layers"] = layers;
    }
    return effects;
}

} // namespace

nlohmann::json summarize(const pm::Scene& scene) {
    const pm::Effects& fx = scene.effects();
    nlohmann::json lights = nlohmann::json::array();
    for (const pm::Light& l : scene.lights())
        lights.push_back({{"name", l.name}, {"type", pm::to_string(l.type)}, {"power", vec(l.power)}});
    nlohmann::json cameras = nlohmann::json::array();
    for (const pm::Camera& c : scene.cameras())
        cameras.push_back({{"name", c.name}, {"eye", vec(c.eye)}, {"target", vec(c.eye + c.forward)},
                           {"up", vec(c.up)}, {"yfov", c.yfov}});
    nlohmann::json effects = nlohmann::json::object();
    for (const pm::EffectInfo& e : pm::kEffects) effects[std::string(e.name)] = decision(fx.*e.decision);
    effects["lights"] = {{"point", fx.point_lights}, {"spot", fx.spot_lights}, {"directional", fx.directional_lights},
                         {"area", fx.area_lights}, {"environment", fx.environment_light}};
    return {
        {"effects", effects},
        {"default_light", scene.default_light()},
        {"cameras", cameras.size()},
        {"camera_poses", cameras},
        {"triangles", scene.triangle_count()},
        {"materials", scene.materials().size()},
        {"lights", lights},
        {"bounds", {{"min", vec(scene.bounds().lo)}, {"max", vec(scene.bounds().hi)}}},
        {"warnings", scene.warnings()},
    };
}

nlohmann::json scene_resource(const StoredScene& stored, const std::optional<CacheEntryInfo>& entry,
                              const std::optional<BuildRecord>& record) {
    const nlohmann::json& sum = stored.summary;
    nlohmann::json r = {
        {"id", stored.id},
        {"name", stored.name},
        {"status", entry ? to_string(entry->status) : "stored"},
        {"progress", entry ? entry->progress : 0.0},
        {"photon_settings", nlohmann::json::parse(pm::to_json(stored.photon_settings))},
        {"effects", effects_with_table(sum.value("effects", nlohmann::json::object()))},
        {"cameras", sum.value("cameras", 0)},
        {"camera_poses", sum.value("camera_poses", nlohmann::json::array())},
        {"triangles", sum.value("triangles", 0)},
        {"bounds", sum.value("bounds", nlohmann::json::object())},
        {"lights", sum.value("lights", nlohmann::json::array())},
        {"default_light", sum.value("default_light", false)},   // the scene had no light and got the default
        {"lighting", to_json(stored.lighting)},                 // the upload's environment / default_light
        {"cached", entry && entry->cached},
        {"upload_bytes", stored.upload_bytes},
        {"created", stored.created},
        {"layers", layer_catalog()},
    };
    if (entry && !entry->phase.empty()) r["phase"] = entry->phase;
    if (entry && entry->status == BuildStatus::failed)
        r["error"] = {{"code", to_string(entry->error_code)}, {"message", entry->error_message}};
    if (!stored.corrupt.empty()) {
        // Quarantined: scene.bin fails its content hash; a re-upload repairs it.
        r["status"] = "corrupt";
        r["error"] = {{"code", "corrupt"},
                      {"message", "the stored copy is corrupt (" + stored.corrupt + "); upload the scene again to repair it"}};
    }

    nlohmann::json warnings = sum.value("warnings", nlohmann::json::array());
    const bool held = entry && entry->cached;
    nlohmann::json bytes = {{"scene", 0}, {"maps", 0}, {"total", 0}};
    if (record) {
        const pm::PhotonMapStats& s = record->stats;
        r["photons"] = {{"global_emitted", s.global_emitted},   {"global_stored", s.global_stored},
                        {"caustic_emitted", s.caustic_emitted}, {"caustic_stored", s.caustic_stored},
                        {"irradiance_points", s.irradiance_points}, {"kd_trees", s.kd_trees_built},
                        {"global_map", {{"built", s.global_built}, {"reason", s.global_reason}}},
                        {"caustic_map", {{"built", s.caustic_built}, {"reason", s.caustic_reason}}}};
        nlohmann::json timings = nlohmann::json::object();
        for (const auto& [name, seconds] : record->timings) timings[name] = seconds;
        r["timings"] = timings;
        for (const std::string& w : s.warnings) warnings.push_back(w);
        if (held)
            bytes = {{"scene", record->scene_bytes},
                     {"maps", record->map_bytes},
                     {"total", record->scene_bytes + record->map_bytes}};
        r["last_build_bytes"] = record->scene_bytes + record->map_bytes;
        // What the renderer will fill, so clients need not re-derive it from effects and maps.
        r["planned_layers"] = record->layers;
    }
    r["bytes"] = bytes;
    r["warnings"] = warnings;
    // The build's predicted cost (the model on the profile stored at
    // upload) and, once a build finished, what it actually cost.
    nlohmann::json cost = nlohmann::json::object();
    if (const std::optional<pm::WorkProfile> work = stored_work(stored))
        cost["predicted"] = build_cost_json(predict_build(*work, stored.photon_settings));
    if (record)
        cost["actual"] = {{"build_seconds", record->seconds},
                          {"build_bytes", record->peak_bytes},
                          {"map_bytes", record->map_bytes},
                          {"global_stored", record->stats.global_stored},
                          {"caustic_stored", record->stats.caustic_stored}};
    r["cost"] = cost;
    return r;
}

} // namespace pmd
