#pragma once
// The effects a scene calls for, as one table. Everything that lists them
// (the CLI's scene report, the service's `effects` JSON, the viewer through
// that JSON) walks kEffects, so adding an effect is its member of Effects,
// its row here, and the analysis that decides it.
#include <photonmap/layers.hpp>

#include <array>
#include <cstdint>
#include <initializer_list>
#include <string>
#include <string_view>
#include <vector>

namespace pm {

// Whether the scene calls for one effect, and why.
struct EffectDecision {
    bool enabled = false;
    std::string reason;
};

// The scene analysis, done once per scene: only the effects it finds are simulated.
struct Effects {
    bool point_lights = false;
    bool spot_lights = false;
    bool directional_lights = false;
    bool area_lights = false;
    bool environment_light = false;      // environment.hpp (constant, image or the default light)
    EffectDecision light_reaches_scene;  // any light can hit any geometry
    EffectDecision caustics;             // specular/transmissive surface lit directly by a light
    EffectDecision refraction;           // any transmissive surface
    EffectDecision glossy;               // any rough specular surface
    EffectDecision diffuse;              // any diffuse surface lit (global map + final gather)
    EffectDecision specular;             // any mirror/glossy/dielectric surface (I2)
    EffectDecision emission;             // emissive geometry (area-light sampling)
    EffectDecision environment;          // an environment light: sampled, and seen where rays escape
    EffectDecision media;                // an absorbing volume (KHR_materials_volume): paths track their medium
};

// A set of layers as bits (bit i: the layer with value i), so table rows stay constexpr.
using LayerMask = std::uint32_t;
constexpr LayerMask layer_mask(std::initializer_list<Layer> layers) {
    LayerMask m = 0;
    for (const Layer l : layers) m |= LayerMask(1) << std::size_t(l);
    return m;
}
static_assert(kLayerCount <= 32, "LayerMask: one bit per layer");

struct EffectInfo {
    std::string_view name;              // the service's `effects` key, the CLI report's row: users script against these
    EffectDecision Effects::*decision;  // where the analysis records it
    std::string_view description;       // when a scene calls for it (one line for help texts and the viewer)
    std::string_view work;              // what the renderer does for it, and so skips when it is off
    LayerMask layers;                   // the layers it can give a frame (each also needs its LayerSource)
};

inline constexpr std::array kEffects{
    EffectInfo{"light_reaches_scene", &Effects::light_reaches_scene,
               "some light hits some geometry",
               "photon tracing and shadow rays; off: no maps, a black image and a warning",
               layer_mask({Layer::direct})},
    EffectInfo{"caustics", &Effects::caustics,
               "a specular or transmissive surface is lit directly and a diffuse surface can receive its caustics",
               "the caustic photon map: caustic photons, its kd-tree and lookups",
               layer_mask({Layer::caustic})},
    EffectInfo{"diffuse", &Effects::diffuse,
               "a diffuse surface exists and light reaches the scene",
               "the global photon map and the final gather over it",
               layer_mask({Layer::indirect, Layer::photons})},
    EffectInfo{"specular", &Effects::specular,
               "a mirror, glossy or dielectric surface exists",
               "recursive specular rays",
               layer_mask({Layer::specular})},
    EffectInfo{"refraction", &Effects::refraction,
               "a transmissive surface exists",
               "refracted rays (part of the specular work)",
               layer_mask({Layer::specular})},
    EffectInfo{"glossy", &Effects::glossy,
               "a rough specular surface exists",
               "glossy lobe samples (part of the specular work)",
               layer_mask({Layer::specular})},
    EffectInfo{"emission", &Effects::emission,
               "emissive geometry exists",
               "area-light sampling and emitted light seen by the camera",
               layer_mask({Layer::emitted})},
    EffectInfo{"environment", &Effects::environment,
               "an environment light (constant, image or the default light)",
               "environment sampling, and its radiance where rays escape",
               layer_mask({Layer::emitted})},
    EffectInfo{"media", &Effects::media,
               "a transmissive solid absorbs (KHR_materials_volume)",
               "medium tracking along paths and medium walks",
               layer_mask({})},
};
inline constexpr std::size_t kEffectCount = kEffects.size();

constexpr bool enables(const EffectInfo& effect, Layer layer) {
    return (effect.layers >> std::size_t(layer)) & 1u;
}

// The layers of one row, in table order.
inline std::vector<Layer> effect_layers(const EffectInfo& effect) {
    std::vector<Layer> out;
    for (const Layer l : kAllLayers)
        if (enables(effect, l)) out.push_back(l);
    return out;
}

} // namespace pm
