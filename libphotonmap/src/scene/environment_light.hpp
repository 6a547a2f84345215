#pragma once
// Turning LoadOptions::environment (or the environment a glTF names) into the
// scene's environment light, and the default light for scenes with none.
#include "scene_data.hpp"

namespace pm::detail {

// Before finalize_scene: decodes the environment (options override the
// glTF's own) into data.environment. Throws SceneError naming the image.
void attach_environment(SceneData& data, const LoadOptions& options);

// In finalize_scene, once area lights exist: lists the environment as a light
// or, when the scene has no light and the default is allowed, adds the
// default light (a uniform white environment) with a warning.
void add_environment_light(SceneData& data);

// Radiance the environment sends along -dir (dir points away from the
// scene); zero without an environment.
glm::vec3 environment_radiance(const SceneData& scene, const glm::vec3& dir);

} // namespace pm::detail
