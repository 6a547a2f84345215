#pragma once
// POST /v1/scenes parameters that shape a scene's light:
//   environment=R,G,B   a constant environment light of that radiance
//   default_light=false no default light for a scene that has none
// They change the scene itself, so they are part of its id (content hash)
// and stored with it. An image environment travels inside the GLB instead
// (scene extras "photonmap_environment", docs/environment.md).
#include "http_types.hpp"

#include <nlohmann/json.hpp>
#include <photonmap/scene.hpp>

#include <glm/vec3.hpp>
#include <optional>
#include <string>

namespace pmd {

struct SceneLighting {
    std::optional<glm::vec3> environment; // constant radiance
    bool default_light = true;
};

bool is_lighting_parameter(const std::string& key);
// Throws QueryError naming the parameter.
SceneLighting parse_lighting_query(const QueryParams& query);
// Canonical text hashed into the scene id; empty for the defaults, so that
// ids of scenes posted without these parameters never change.
std::string lighting_key(const SceneLighting& lighting);
nlohmann::json to_json(const SceneLighting& lighting);
SceneLighting lighting_from_json(const nlohmann::json& j); // missing fields: defaults
void apply(const SceneLighting& lighting, pm::LoadOptions& options);

} // namespace pmd
