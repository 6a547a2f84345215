#pragma once
// The component layers of a frame, as one table. Everything that lists
// layers (frame allocation and accumulation, `combined`, EXR channels, CLI
// `--layers` names and help, the service's X-Photonmap-Layers header and scene
// JSON, the web viewer's buttons) walks kLayers, so adding a layer is its
// enumerator and its row here, plus the integrator code that fills it.
#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace pm {

enum class Layer : std::size_t { combined, direct, specular, caustic, indirect, emitted, photons };

// What a scene must have for a layer to exist in its frames (the render plan).
enum class LayerSource {
    always,      // every frame
    lights,      // a light that reaches the scene (next-event estimation)
    specular,    // specular or glossy lobes (recursive ray tracing)
    caustic_map, // a built caustic photon map
    global_map,  // a built global photon map
    emission,    // emissive surfaces or an environment seen by the camera
};

struct LayerInfo {
    Layer id;
    std::string_view name;        // CLI --layers, EXR channel prefix, service `layer=`: users script against these
    std::string_view description; // one line for help texts and the viewer
    bool in_combined;             // sums into `combined`
    LayerSource source;
    bool on_request;              // computed only when asked for (RenderOptions::photons_view): it costs a lookup per sample
    std::string_view timing;      // its CPU share in Frame::timings as "render: <timing>"; empty: not timed apart
};

inline constexpr std::array kLayers{
    LayerInfo{Layer::combined, "combined", "the image: every layer marked in_combined, summed", false, LayerSource::always, false, ""},
    LayerInfo{Layer::direct, "direct", "direct light on diffuse lobes (shadow rays)", true, LayerSource::lights, false, "direct"},
    LayerInfo{Layer::specular, "specular", "specular and glossy reflection and refraction (recursive rays)", true, LayerSource::specular, false, "specular"},
    LayerInfo{Layer::caustic, "caustic", "caustics on diffuse lobes (caustic photon map)", true, LayerSource::caustic_map, false, "caustic"},
    LayerInfo{Layer::indirect, "indirect", "indirect diffuse light (final gather over the global map)", true, LayerSource::global_map, false, "indirect"},
    LayerInfo{Layer::emitted, "emitted", "light emitted towards the camera (emitters, environment)", true, LayerSource::emission, false, ""},
    LayerInfo{Layer::photons, "photons", "the global photon map seen directly (a diagnostic view)", false, LayerSource::global_map, true, "photons view"},
};
inline constexpr std::size_t kLayerCount = kLayers.size();

namespace detail {
constexpr bool layer_rows_in_enum_order() {
    for (std::size_t i = 0; i < kLayers.size(); ++i)
        if (std::size_t(kLayers[i].id) != i) return false;
    return true;
}
constexpr std::array<Layer, kLayerCount> layer_ids() {
    std::array<Layer, kLayerCount> ids{};
    for (std::size_t i = 0; i < kLayerCount; ++i) ids[i] = kLayers[i].id;
    return ids;
}
} // namespace detail
static_assert(detail::layer_rows_in_enum_order(), "kLayers: row i must describe the enumerator with value i");

// Every layer, in table order (what `for (Layer l : kAllLayers)` walks).
inline constexpr std::array<Layer, kLayerCount> kAllLayers = detail::layer_ids();

constexpr const LayerInfo& layer_info(Layer l) { return kLayers[std::size_t(l)]; }

std::string to_string(Layer layer);
std::string to_string(LayerSource source);
std::optional<Layer> layer_from_string(const std::string& name);
std::string layer_names(); // "combined, direct, ...": for help texts and error messages

} // namespace pm
