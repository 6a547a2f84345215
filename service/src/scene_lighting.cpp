#include "scene_lighting.hpp"

#include "query_params.hpp"

#include <cstdio>

namespace pmd {

bool is_lighting_parameter(const std::string& key) { return key == "environment" || key == "default_light"; }

SceneLighting parse_lighting_query(const QueryParams& query) {
    SceneLighting l;
    for (const auto& [key, value] : query) {
        if (key == "environment") {
            const glm::vec3 c = parse_vec3(key, value);
            if (c.x < 0.0f || c.y < 0.0f || c.z < 0.0f)
                throw QueryError(key, "environment: radiance R,G,B must be >= 0, got '" + value + "'");
            l.environment = c;
        } else if (key == "default_light") {
            if (value == "true" || value == "1") l.default_light = true;
            else if (value == "false" || value == "0") l.default_light = false;
            else throw QueryError(key, "default_light: expected true or false, got '" + value + "'");
        }
    }
    return l;
}

std::string lighting_key(const SceneLighting& l) {
    std::string key;
    if (l.environment) {
        char buf[96];
        // %.9g round-trips a float: equal radiances give equal ids.
        std::snprintf(buf, sizeof buf, "environment=%.9g,%.9g,%.9g\n", l.environment->x, l.environment->y,
                      l.environment->z);
        key += buf;
    }
    if (!l.default_light) key += "default_light=false\n";
    return key;
}

nlohmann::json to_json(const SceneLighting& l) {
    nlohmann::json j = {{"default_light", l.default_light}};
    j["environment"] = l.environment ? nlohmann::json::array({l.environment->x, l.environment->y, l.environment->z})
                                     : nlohmann::json(nullptr);
    return j;
}

SceneLighting lighting_from_json(const nlohmann::json& j) {
    SceneLighting l;
    if (!j.is_object()) return l;
    l.default_light = j.value("default_light", true);
    if (j.contains("environment") && j["environment"].is_array() && j["environment"].size() == 3)
        l.environment = glm::vec3(j["environment"][0].get<float>(), j["environment"][1].get<float>(),
                                  j["environment"][2].get<float>());
    return l;
}

void apply(const SceneLighting& l, pm::LoadOptions& options) {
    if (l.environment) options.environment = pm::Environment::constant(*l.environment);
    options.default_light = l.default_light;
}

} // namespace pmd
