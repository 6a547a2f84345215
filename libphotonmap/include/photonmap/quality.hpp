#pragma once
// Quality presets taken from the measured accuracy-vs-time Pareto front of
// the Cornell box (bench/, docs/accuracy.md). A preset sets both
// photon and render settings; explicit settings applied afterwards override it.
#include <photonmap/settings.hpp>
#include <string>
#include <vector>

namespace pm {

// "preview", "default" or "final"; throws SettingsError naming the choices.
void apply_quality(const std::string& preset, PhotonSettings& photons, RenderSettings& render);
std::vector<std::string> quality_names();

} // namespace pm
