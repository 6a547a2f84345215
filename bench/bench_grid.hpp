#pragma once
// The settings the accuracy-vs-time benchmark sweeps.
#include <photonmap/settings.hpp>
#include <string>
#include <vector>

namespace pm::bench {

struct Config {
    std::string name;   // e.g. "global_photons=500000"
    std::string sweep;  // the knob varied ("ladder" for the joint quality ladder)
    double value = 0;   // the knob's value, for plots
    PhotonSettings photons;
    RenderSettings render;
};

// One-knob-at-a-time sweeps around the defaults, plus a joint ladder from
// very fast to very accurate that traces the Pareto front.
std::vector<Config> full_grid();
// A handful of cheap configurations for CI (photons grow along a ladder).
std::vector<Config> smoke_grid();
// Effects: automatic analysis vs caustics forced on (for a diffuse-only scene).
std::vector<Config> effects_grid();

} // namespace pm::bench
