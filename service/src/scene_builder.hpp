#pragma once
// How the service turns stored bytes into cached assets: load the upload
// without access to any file or URL, then build the photon maps with progress
// and cancellation wired to the cache entry.
#include "map_cache.hpp"
#include "metrics.hpp"
#include "scene_store.hpp"

#include <photonmap/settings.hpp>

#include <memory>
#include <span>
#include <string>

namespace pmd {

// How every upload loads: allow_external_files = false (a uri that is not a
// data: URI is a pm::SceneError; the library owns that policy), the upload's
// environment / default_light parameters, and the JSON limits.
pm::LoadOptions upload_options(const std::string& source_name, const SceneLighting& lighting,
                               const pm::JsonLimits& json = {}, std::size_t max_texture_bytes = 0);

// pm::Scene::load_from_memory with upload_options (stored bytes: they passed
// the JSON limits when uploaded). Throws pm::SceneError on bad input.
std::shared_ptr<const pm::Scene> load_upload(std::span<const unsigned char> bytes, const std::string& source_name,
                                             const SceneLighting& lighting = {}, std::size_t max_texture_bytes = 0);

// The build function for MapCache: reads the scene from `store` (unless
// preloaded), builds its maps with the stored photon settings and counts
// photons traced and kd-trees built in `metrics`.
// Stored scenes reload within `max_texture_bytes` (--max-texture-bytes).
BuildFunction make_scene_builder(SceneStore& store, Metrics& metrics, pm::ThreadSettings threads,
                                 std::size_t max_texture_bytes = 0);

} // namespace pmd
