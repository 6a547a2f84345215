// Range checks of the settings structs: one place, named after the field.
#include <photonmap/error.hpp>
#include <photonmap/settings.hpp>

#include <cstdint>

namespace pm {

void validate(const PhotonSettings& s) {
    constexpr std::uint64_t kMaxPhotons = 200'000'000;
    if (s.global_photons > kMaxPhotons) throw SettingsError("global_photons", "global_photons must be <= 2e8");
    if (s.caustic_photons > kMaxPhotons) throw SettingsError("caustic_photons", "caustic_photons must be <= 2e8");
    if (s.max_depth < 1 || s.max_depth > 1000) throw SettingsError("max_depth", "max_depth must be in [1, 1000]");
    if (s.global_k < 1 || s.global_k > 10000) throw SettingsError("global_k", "global_k must be in [1, 10000]");
    if (!(s.global_radius > 0.0 && s.global_radius <= 1.0)) throw SettingsError("global_radius", "global_radius must be in (0, 1]");
    if (s.irradiance_stride < 0)
        throw SettingsError("irradiance_stride", "irradiance_stride must be >= 0 (0: no precompute)");
    if (s.energy_compensation < 0 || s.energy_compensation > 1)
        throw SettingsError("energy_compensation", "energy_compensation must be 0 (off) or 1 (Kulla-Conty)");
}

void validate(const RenderSettings& s) {
    if (s.width < 1 || s.width > 16384) throw SettingsError("width", "width must be in [1, 16384]");
    if (s.height < 1 || s.height > 16384) throw SettingsError("height", "height must be in [1, 16384]");
    if (s.spp < 1 || s.spp > 65536) throw SettingsError("spp", "spp must be in [1, 65536]");
    if (s.max_spp < 0 || s.max_spp > 65536) throw SettingsError("max_spp", "max_spp must be in [0, 65536]");
    if (!(s.adaptive_error > 0.0 && s.adaptive_error <= 1e6))
        throw SettingsError("adaptive_error", "adaptive_error must be in (0, 1e6]");
    if (s.gather_rays < 0 || s.gather_rays > 65536) throw SettingsError("gather_rays", "gather_rays must be in [0, 65536]");
    if (s.area_samples < 1 || s.area_samples > 4096) throw SettingsError("area_samples", "area_samples must be in [1, 4096]");
    if (s.caustic_k < 1 || s.caustic_k > 10000) throw SettingsError("caustic_k", "caustic_k must be in [1, 10000]");
    if (!(s.caustic_radius > 0.0 && s.caustic_radius <= 1.0)) throw SettingsError("caustic_radius", "caustic_radius must be in (0, 1]");
    if (s.glossy_samples < 1 || s.glossy_samples > 4096) throw SettingsError("glossy_samples", "glossy_samples must be in [1, 4096]");
    if (s.max_specular_depth < 0 || s.max_specular_depth > 64)
        throw SettingsError("max_specular_depth", "max_specular_depth must be in [0, 64]");
}

} // namespace pm
