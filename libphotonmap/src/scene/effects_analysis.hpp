#pragma once
#include "scene_data.hpp"

namespace pm::detail {

// Which effects the scene calls for, found once per scene by probe photons
// from every light plus deterministic light-to-surface visibility tests (so a
// small mirror the probes miss still gets its caustics).
Effects analyse_effects(const SceneData& scene);

} // namespace pm::detail
