// String names of the public enums: what CLI flags, JSON and EXR channels use.
#include <photonmap/error.hpp>
#include <photonmap/frame.hpp>
#include <photonmap/settings.hpp>

namespace pm {

std::string to_string(Layer layer) {
    if (std::size_t(layer) >= kLayerCount) return "unknown";
    return std::string(layer_info(layer).name);
}

std::string to_string(LayerSource source) {
    switch (source) {
    case LayerSource::always: return "always";
    case LayerSource::lights: return "lights";
    case LayerSource::specular: return "specular";
    case LayerSource::caustic_map: return "caustic_map";
    case LayerSource::global_map: return "global_map";
    case LayerSource::emission: return "emission";
    }
    return "unknown";
}

std::optional<Layer> layer_from_string(const std::string& name) {
    for (const LayerInfo& l : kLayers)
        if (l.name == name) return l.id;
    return std::nullopt;
}

std::string layer_names() {
    std::string s;
    for (const LayerInfo& l : kLayers) s += (s.empty() ? "" : ", ") + std::string(l.name);
    return s;
}

const Image& Frame::layer(Layer l) const {
    const auto& img = layers[std::size_t(l)];
    if (!img) throw Error("layer '" + to_string(l) + "' is absent: the scene does not call for it");
    return *img;
}

const char* to_string(StopRule r) {
    switch (r) {
    case StopRule::samples: return "samples";
    case StopRule::target_error: return "target_error";
    case StopRule::time_budget: return "time_budget";
    case StopRule::error_floor: return "error_floor";
    case StopRule::round_limit: return "round_limit";
    case StopRule::caller: return "caller";
    }
    return "samples";
}

std::string to_string(Toggle t) {
    switch (t) {
    case Toggle::automatic: return "auto";
    case Toggle::on: return "on";
    case Toggle::off: return "off";
    }
    return "auto";
}

Toggle toggle_from_string(const std::string& s) {
    if (s == "auto") return Toggle::automatic;
    if (s == "on") return Toggle::on;
    if (s == "off") return Toggle::off;
    throw SettingsError("'" + s + "' is not one of auto, on, off");
}

} // namespace pm
