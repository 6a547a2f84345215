// The pilot trace of the cost model: a few thousand photons of each map the
// build will make, traced on the build's own streams, to learn how many
// photons a scene stores per photon emitted (a closed box stores every
// bounce; an open scene loses most photons to the sky; the caustic map keeps
// only L S+ D paths).
#include <photonmap/cost.hpp>

#include "../photons/photon_tracer.hpp"
#include "../render/camera_rays.hpp"
#include "../scene/scene_data.hpp"
#include "../scene/make_surface.hpp"
#include <photonmap/scene.hpp>

#include <chrono>

namespace pm {

namespace {

bool map_called_for(Toggle toggle, const EffectDecision& effect) {
    return toggle == Toggle::on || (toggle == Toggle::automatic && effect.enabled);
}

// What the camera sees first decides much of a sample's cost: glossy lobes
// take glossy_samples rays, mirrors and glass whole specular chains.
void camera_pilot(const Scene& scene, WorkProfile& w) {
    constexpr int kGrid = 64;
    const detail::SceneData& sd = scene.data();
    const detail::CameraRays rays(scene.camera(0), kGrid, kGrid);
    int glossy = 0, specular = 0, miss = 0;
    for (int y = 0; y < kGrid; ++y)
        for (int x = 0; x < kGrid; ++x) {
            const detail::Ray ray = rays.ray(float(x) + 0.5f, float(y) + 0.5f);
            const detail::Hit hit = sd.bvh->intersect(ray);
            if (!hit.valid()) {
                ++miss;
                continue;
            }
            const detail::Surface s = detail::make_surface(sd, ray, hit);
            if (!s.material) continue;
            if (s.material->is_glossy()) ++glossy;
            else if (s.material->is_specular()) ++specular;
        }
    const double n = double(kGrid) * kGrid;
    w.camera_glossy = glossy / n;
    w.camera_specular = specular / n;
    w.camera_miss = miss / n;
}

} // namespace

WorkProfile profile_work(const Scene& scene, const PhotonSettings& settings, std::uint64_t pilot_photons) {
    const auto t0 = std::chrono::steady_clock::now();
    const detail::SceneData& sd = scene.data();
    WorkProfile w;
    w.triangles = scene.triangle_count();
    w.lights = scene.lights().size();
    w.environment = sd.effects.environment.enabled;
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
    camera_pilot(scene, w);
    w.pilot_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return w;
}

} // namespace pm
