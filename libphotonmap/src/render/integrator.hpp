#pragma once
// The four components of METHOD.md at one camera sample:
//   I1 direct (shadow rays), I2 specular/glossy (recursive ray tracing),
//   I3 caustics (caustic map), I4 indirect diffuse (final gather over the
//   precomputed global-map irradiance), plus emitted light and the `photons`
//   view of the global map.
#include "../geometry/ray.hpp"
#include "../photons/photon_maps_data.hpp"
#include "../sampling/rng.hpp"
#include "../scene/scene_data.hpp"
#include "../shading/surface.hpp"
#include <photonmap/settings.hpp>

#include <glm/vec3.hpp>
#include <array>
#include <optional>

namespace pm::detail {

// Per-thread CPU seconds spent in each component, for the phase breakdown.
// Sampled: only samples the renderer marks `active` (1 in kClockEvery) read
// the clock, since a clock read per component per sample cost ~3-5 % of a frame.
struct ComponentClock {
    enum Slot { camera, direct, specular, caustic, indirect, photons, count };
    static constexpr int kClockEvery = 16;
    std::array<double, count> seconds{};
    bool active = true;
};

struct LayerSample {
    glm::vec3 emitted{0.0f}, direct{0.0f}, specular{0.0f}, caustic{0.0f}, indirect{0.0f}, photons{0.0f};
};

// What the render plan runs; anything false costs nothing.
struct RenderPlan {
    bool direct = false;
    bool specular = false;
    bool caustic = false;
    bool indirect = false;
    bool photons = false;
    bool emitted = false;
    bool record_caches = false; // h10 cache: read/fill the maps' world-space caches (src/cache/)
};

class Integrator {
public:
    Integrator(const SceneData& scene, const PhotonMapsData& maps, const RenderSettings& settings,
               const RenderPlan& plan);

    LayerSample sample(const Ray& camera_ray, Rng& rng, ComponentClock& clock) const;

private:
    // Full radiance along a ray (every component), for specular chains.
    glm::vec3 radiance(const Ray& ray, int depth, Rng& rng) const;
    // Diffuse reflected radiance at a surface: direct + caustic + indirect.
    glm::vec3 diffuse_radiance(const Surface& s, const glm::vec3& wo, int depth, Rng& rng) const;
    glm::vec3 direct_irradiance(const Surface& s, int area_samples, Rng& rng) const;
    glm::vec3 caustic_irradiance(const Surface& s) const;
    glm::vec3 gather_irradiance(const Surface& s, int rays, Rng& rng) const;
    // Radiance reflected and transmitted by the specular part of s.
    glm::vec3 specular_radiance(const Surface& s, const Ray& in, int depth, Rng& rng, int glossy_samples) const;
    // Follows a ray through mirrors and glass to the first diffuse hit.
    struct DiffuseEnd {
        Surface surface;
        glm::vec3 throughput;
    };
    std::optional<DiffuseEnd> follow_to_diffuse(Ray ray, Rng& rng) const;
    glm::vec3 emitted(const Surface& s) const;

    // h10 cache (integrator_cache.cpp): I3 and I4 through the maps' world-space
    // record caches when the plan allows, else the per-sample estimates above.
    glm::vec3 cached_caustic_irradiance(const Surface& s) const;
    glm::vec3 cached_gather_irradiance(const Surface& s, int rays, Rng& rng) const;
    glm::vec3 gather_record(std::uint32_t index) const;

    const SceneData& m_scene;
    const PhotonMapsData& m_maps;
    RenderSettings m_settings;
    RenderPlan m_plan;
    float m_caustic_radius;
};

} // namespace pm::detail
