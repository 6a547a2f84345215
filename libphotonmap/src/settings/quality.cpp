#include <photonmap/error.hpp>
#include <photonmap/quality.hpp>

namespace pm {

namespace {

struct Preset {
    const char* name;
    std::uint64_t global_photons;
    std::uint64_t caustic_photons;
    int spp;
    int max_spp;          // adaptive: flagged pixels (edges, noisy) go up to this many
    double adaptive_error;
    int gather_rays;
    bool progressive; // render_progressive's passes after the first frame
};

// Tuned for the world-space caches and adaptive sampling
// (docs/performance.md): indirect and caustic light come smooth from the
// caches, so the error is in edges (the light's outline, its reflections),
// which the second pass refines with up to max_spp samples. What each preset
// costs and how close it gets: docs/accuracy.md (bench/results/pareto.md).
constexpr Preset kPresets[] = {
    {"preview", 50'000, 500'000, 1, 5, 0.04, 2, false},
    {"default", 200'000, 2'000'000, 1, 17, 0.02, 4, false},
    {"final", 500'000, 5'000'000, 4, 40, 0.01, 8, false},
    // The default frame first, then progressive passes: the cheapest passes
    // that still refine the light's outline (docs/progressive.md).
    {"converge", 200'000, 2'000'000, 1, 17, 0.02, 4, true},
};

} // namespace

void apply_quality(const std::string& name, PhotonSettings& photons, RenderSettings& render) {
    for (const Preset& p : kPresets) {
        if (name != p.name) continue;
        photons.global_photons = p.global_photons;
        photons.caustic_photons = p.caustic_photons;
        render.spp = p.spp;
        render.max_spp = p.max_spp;
        render.adaptive_error = p.adaptive_error;
        render.gather_rays = p.gather_rays;
        return;
    }
    throw SettingsError("quality", "quality: '" + name + "' is not one of preview, default, final, converge");
}

bool is_progressive_quality(const std::string& name) {
    for (const Preset& p : kPresets)
        if (name == p.name) return p.progressive;
    return false;
}

std::vector<std::string> quality_names() {
    std::vector<std::string> names;
    for (const Preset& p : kPresets) names.emplace_back(p.name);
    return names;
}

} // namespace pm
