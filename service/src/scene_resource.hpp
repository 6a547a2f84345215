#pragma once
// JSON views of scenes: the analysis stored at upload and the scene resource
// that GET /v1/scenes/{id} answers (docs/api.md).
#include "map_cache.hpp"
#include "scene_store.hpp"

#include <nlohmann/json.hpp>
#include <photonmap/scene.hpp>

#include <optional>

namespace pmd {

// Effects, cameras, triangles, lights, bounds and loader warnings of a scene.
nlohmann::json summarize(const pm::Scene& scene);

// The scene resource. Without a cache entry the status is "stored": the upload
// is kept, its maps are not in memory and are built on first use.
nlohmann::json scene_resource(const StoredScene& stored, const std::optional<CacheEntryInfo>& entry,
                              const std::optional<BuildRecord>& record);

} // namespace pmd
