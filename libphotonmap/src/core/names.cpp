// String names of the public enums: what CLI flags, JSON and EXR channels use.
#include <photonmap/error.hpp>
#include <photonmap/frame.hpp>
#include <photonmap/settings.hpp>

namespace pm {

std::string to_string(Layer layer) {
    switch (layer) {
    case Layer::combined: return "combined";
    case Layer::direct: return "direct";
    case Layer::specular: return "specular";
    case Layer::caustic: return "caustic";
    case Layer::indirect: return "indirect";
    case Layer::emitted: return "emitted";
    case Layer::photons: return "photons";
    }
    return "unknown";
}

std::optional<Layer> layer_from_string(const std::string& name) {
    for (Layer l : kAllLayers)
        if (to_string(l) == name) return l;
    return std::nullopt;
}

const Image& Frame::layer(Layer l) const {
    const auto& img = layers[std::size_t(l)];
    if (!img) throw Error("layer '" + to_string(l) + "' is absent: the scene does not call for it");
    return *img;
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
