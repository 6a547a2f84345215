#pragma once
// The four components of docs/method.md at one camera sample:
//   I1 direct (shadow rays), I2 specular/glossy (recursive ray tracing),
//   I3 caustics (caustic map), I4 indirect diffuse (final gather over the
//   precomputed global-map irradiance), plus emitted light and the `photons`
//   view of the global map.
#include "../geometry/ray.hpp"
#include "../photons/photon_maps_data.hpp"
#include "../sampling/rng.hpp"
#include "../scene/scene_data.hpp"
#include "../shading/gltf_bsdf.hpp"
#include "../shading/medium_stack.hpp"
#include "../scene/make_surface.hpp"
#include <photonmap/layers.hpp>
#include <photonmap/settings.hpp>

#include <glm/vec3.hpp>
#include <array>
#include <optional>
#include <vector>

namespace pm::detail {

// Per-thread CPU seconds spent in each component, for the phase breakdown:
// a slot per layer (those with a LayerInfo::timing are timed) and one for the
// camera rays. Sampled: only samples the renderer marks `active` (1 in
// kClockEvery) read the clock, since a clock read per component per sample
// cost ~3-5 % of a frame.
struct ComponentClock {
    static constexpr std::size_t camera = kLayerCount; // the slot after the layers'
    static constexpr std::size_t count = kLayerCount + 1;
    static constexpr std::size_t slot(Layer l) { return std::size_t(l); }
    static constexpr int kClockEvery = 16;
    std::array<double, count> seconds{};
    bool active = true;
};

// Internal and testing options.
enum class GlossyStrategy { mis, light, bsdf }; // how direct light reaches glossy lobes from area lights

struct IntegratorOptions {
    GlossyStrategy glossy = GlossyStrategy::mis;
};

// One camera sample's radiance per layer; the `combined` slot stays zero (the
// renderer sums the in_combined layers).
struct LayerSample {
    std::array<glm::vec3, kLayerCount> value{};
    glm::vec3& operator[](Layer l) { return value[std::size_t(l)]; }
    const glm::vec3& operator[](Layer l) const { return value[std::size_t(l)]; }
};

// What the render plan runs; a layer not planned costs nothing.
struct RenderPlan {
    std::array<bool, kLayerCount> layers{};
    bool record_caches = false; // read/fill the maps' world-space caches (photons/map_caches.hpp)
    bool approximate_glossy = true; // RenderOptions::approximate_glossy
    const PhotonMapsData* radius_guide = nullptr; // RenderOptions::radius_guide
    float radius_scale = 1.0f;
    bool operator[](Layer l) const { return layers[std::size_t(l)]; }
    void plan(Layer l, bool on = true) { layers[std::size_t(l)] = on; }
};

// How a ray was sampled, for MIS weights on the emitters it hits.
struct RayOrigin {
    float bsdf_pdf = 0.0f;   // solid-angle density of the BSDF sample; 0: camera or delta lobe
    float bsdf_count = 1.0f; // BSDF samples taken at the vertex
    float light_count = 1.0f; // light samples per area light taken there
    glm::vec3 from{0.0f};    // the vertex
    glm::vec3 normal{0.0f};  // its shading normal, facing the viewer: the environment's cosine samples' frame
    float lobe_roughness = 0.0f; // roughness of the glossy lobe that sampled the ray; 0: camera or delta lobe
};

class Integrator {
public:
    Integrator(const SceneData& scene, const PhotonMapsData& maps, const RenderSettings& settings,
               const RenderPlan& plan, const IntegratorOptions& options = {});

    LayerSample sample(const Ray& camera_ray, Rng& rng, ComponentClock& clock) const;

    // The media the camera ray starts in (found once per origin and thread).
    MediumStack camera_media(const glm::vec3& origin) const;

private:
    // Every ray below travels in `medium` (empty unless the scene has an
    // absorbing volume): its segment to the next hit, its shadow rays and the
    // gather rays it spawns are attenuated by Beer-Lambert there.

    // Full radiance along a ray (every component), for specular chains; beta is
    // the throughput so far (Russian roulette past kMinDepth).
    glm::vec3 radiance(const Ray& ray, int depth, const glm::vec3& beta, const RayOrigin& origin,
                       const MediumStack& medium, Rng& rng) const;
    // Next-event estimation for every light: f |cos| E per lobe, the glossy part MIS-weighted.
    struct Direct {
        glm::vec3 diffuse{0.0f}, glossy{0.0f};
    };
    // glossy_samples: BSDF samples the glossy lobe takes at this vertex (for the MIS weight);
    // 0: none, so next-event estimation carries the glossy lobe's direct light alone.
    Direct direct_light(const Surface& s, const GltfBsdf& bsdf, int area_samples, int glossy_samples,
                        const MediumStack& medium, Rng& rng) const;
    glm::vec3 caustic_irradiance(const Surface& s) const;
    // The global map's irradiance where a gather ray ends: the precomputed
    // point's, or with a radius guide a fixed-radius estimate.
    glm::vec3 global_irradiance(const glm::vec3& p, const glm::vec3& normal) const;
    // Indirect diffuse irradiance: cosine-distributed final-gather rays about
    // the shading normal. `direction`, when given, receives the direction of
    // the vector irradiance (unit; the normal when nothing arrives).
    glm::vec3 gather_irradiance(const Surface& s, int rays, const MediumStack& medium, Rng& rng,
                                glm::vec3* direction = nullptr) const;
    // Radiance a gather ray brings back: at each hit the d/s/t roulette of the
    // photon tracer picks the irradiance lookup (d) or a continuation (s, t).
    glm::vec3 follow_gather(Ray ray, MediumStack medium, Rng& rng) const;
    glm::vec3 follow_gather(Ray ray, Hit hit, Surface s, MediumStack medium, Rng& rng) const;
    // The global map seen directly: follow_gather from the camera hit.
    glm::vec3 photons_view(const Surface& s, const Hit& hit, const Ray& ray, const MediumStack& medium,
                           Rng& rng) const;
    // Diffuse reflected radiance at a surface from caustics + indirect (direct is the caller's).
    glm::vec3 diffuse_radiance(const Surface& s, const GltfBsdf& bsdf, int depth, const MediumStack& medium,
                               Rng& rng) const;
    // Radiance reflected and transmitted by the specular lobes (glossy NEE included).
    // glossy_direct: the MIS-weighted next-event estimate on the glossy lobe.
    glm::vec3 specular_radiance(const Surface& s, const GltfBsdf& bsdf, int depth, const glm::vec3& beta,
                                const MediumStack& medium, Rng& rng, int glossy_samples,
                                const glm::vec3& glossy_direct) const;
    // Emitted radiance towards the ray, MIS-weighted when a BSDF sample found it.
    glm::vec3 emitted(const Surface& s, const Ray& ray, const Hit& hit, const RayOrigin& origin) const;
    // MIS weight of the environment seen by a ray that escaped (1 unless a glossy lobe sampled it).
    float escaped_weight(const Ray& ray, const RayOrigin& origin) const;

    // integrator_cache.cpp: I3 and I4 through the maps' world-space
    // record caches when the plan allows, else the per-sample estimates above.
    glm::vec3 cached_caustic_irradiance(const Surface& s) const;
    glm::vec3 cached_gather_irradiance(const Surface& s, int rays, const MediumStack& medium, Rng& rng) const;
    RecordValue gather_record(std::uint32_t index) const;

    const SceneData& m_scene;
    const PhotonMapsData& m_maps;
    RenderSettings m_settings;
    RenderPlan m_plan;
    IntegratorOptions m_options;
    BsdfOptions m_bsdf;
    float m_caustic_radius;
    std::vector<int> m_light_of_mesh; // area light index per mesh, -1 for none
    // Paths track their media: the scene has an absorbing volume (Beer-Lambert)
    // or a solid dielectric (the radiance factor of a refraction).
    bool m_media = false;
    std::uint64_t m_id = 0;           // unique per integrator: keys the per-thread camera_media memo
};

} // namespace pm::detail
