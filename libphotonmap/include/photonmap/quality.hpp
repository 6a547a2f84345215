#pragma once
// Quality presets taken from the measured accuracy-vs-time Pareto front of
// the Cornell box (bench/, docs/accuracy.md). A preset sets both
// photon and render settings; explicit settings applied afterwards override it.
#include <photonmap/settings.hpp>
#include <string>
#include <vector>

namespace pm {

// "preview", "default", "final" or "converge"; throws SettingsError naming the choices.
void apply_quality(const std::string& preset, PhotonSettings& photons, RenderSettings& render);
std::vector<std::string> quality_names();
// "converge": the preset's frame is the first pass of render_progressive
// (progressive.hpp), whose passes go on until a time budget or target error.
bool is_progressive_quality(const std::string& preset);

} // namespace pm
