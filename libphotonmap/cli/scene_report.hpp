#pragma once
// What `photonmap info` and `photonmap render` print about a scene (stderr).
#include <photonmap/scene.hpp>

namespace pm::cli {

void print_scene(const Scene& scene);       // size and loader warnings
void print_lights(const Scene& scene);      // type and emitted power
void print_materials(const Scene& scene);   // d/s/t, roughness, IOR, emission
void print_textures(const Scene& scene);    // count, size, format, colour space, the slots using each
void print_effects(const Effects& effects); // the analysis: which maps and layers

} // namespace pm::cli
