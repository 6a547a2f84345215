// The pilot trace of the cost model: a few thousand photons of each map the
// build will make, traced on the build's own streams, to learn how many
// photons a scene stores per photon emitted (a closed box stores every
// bounce; an open scene loses most photons to the sky; the caustic map keeps
// only L S+ D paths).
#include <photonmap/cost.hpp>

#include "../photons/photon_tracer.hpp"
#include "../scene/scene_data.hpp"
#include <photonmap/scene.hpp>

#include <chrono>

namespace pm {

namespace {

bool map_called_for(Toggle toggle, const EffectDecision& effect) {
    return toggle == Toggle::on || (toggle == Toggle::automatic && effect.enabled);
}

} // namespace

WorkProfile profile_work(const Scene& scene, const PhotonSettings& settings, std::uint64_t pilot_photons) {
    const auto t0 = std::chrono::steady_clock::now();
    const detail::SceneData& sd = scene.data();
    WorkProfile w;
    w.triangles = scene.triangle_count();
    w.lights = scene.lights().size();
    const bool lit = sd.effects.light_reaches_scene.enabled;
    w.global_map = lit && settings.global_photons > 0 && map_called_for(settings.global_map, sd.effects.diffuse);
    w.caustic_map = lit && settings.caustic_photons > 0 && map_called_for(settings.caustics, sd.effects.caustics);
    w.pilot_photons = pilot_photons;
    detail::BsdfOptions bsdf;
    bsdf.multiple_scattering = settings.energy_compensation != 0;
    auto stored_fraction = [&](detail::PhotonPass pass) {
        if (pilot_photons == 0) return 0.0;
        detail::TraceStats ts;
        const auto photons =
            detail::trace_photons(sd, pass, pilot_photons, settings.max_depth, bsdf, settings.seed, {}, nullptr, &ts);
        return ts.emitted > 0 ? double(photons.size()) / double(ts.emitted) : 0.0;
    };
    if (w.global_map) w.global_stored_per_emitted = stored_fraction(detail::PhotonPass::global);
    if (w.caustic_map) w.caustic_stored_per_emitted = stored_fraction(detail::PhotonPass::caustic);
    w.pilot_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return w;
}

} // namespace pm
