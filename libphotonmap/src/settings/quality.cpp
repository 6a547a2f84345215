#include <photonmap/error.hpp>
#include <photonmap/quality.hpp>

namespace pm {

namespace {

struct Preset {
    const char* name;
    std::uint64_t global_photons;
    std::uint64_t caustic_photons;
    int spp;
    int gather_rays;
};

// Points on the measured Pareto front (README table): each step roughly
// halves the error for a few times the time.
constexpr Preset kPresets[] = {
    {"preview", 50'000, 500'000, 4, 2},
    {"default", 200'000, 2'000'000, 16, 4},
    {"final", 500'000, 5'000'000, 36, 8},
};

} // namespace

void apply_quality(const std::string& name, PhotonSettings& photons, RenderSettings& render) {
    for (const Preset& p : kPresets) {
        if (name != p.name) continue;
        photons.global_photons = p.global_photons;
        photons.caustic_photons = p.caustic_photons;
        render.spp = p.spp;
        render.gather_rays = p.gather_rays;
        return;
    }
    throw SettingsError("quality: '" + name + "' is not one of preview, default, final");
}

std::vector<std::string> quality_names() {
    std::vector<std::string> names;
    for (const Preset& p : kPresets) names.emplace_back(p.name);
    return names;
}

} // namespace pm
