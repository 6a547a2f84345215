#include <photonmap/error.hpp>
#include <photonmap/settings_io.hpp>

#include <nlohmann/json.hpp>

#include <charconv>
#include <cmath>
#include <functional>
#include <map>

namespace pm {

namespace {

// One table per struct: field name -> (read from text, write to JSON).
template <class S>
struct Field {
    std::function<void(S&, const std::string&)> parse;
    std::function<void(const S&, nlohmann::json&, const std::string&)> dump;
};

template <class T>
T parse_number(const std::string& key, const std::string& text) {
    T value{};
    const char* begin = text.data();
    const char* end = begin + text.size();
    std::from_chars_result r;
    if constexpr (std::is_floating_point_v<T>) r = std::from_chars(begin, end, value);
    else r = std::from_chars(begin, end, value);
    if (r.ec != std::errc() || r.ptr != end || text.empty())
        throw SettingsError(key + ": '" + text + "' is not a valid " +
                            (std::is_floating_point_v<T> ? "number" : "integer"));
    if constexpr (std::is_floating_point_v<T>)
        if (!std::isfinite(value)) throw SettingsError(key + ": must be finite");
    return value;
}

template <class S, class T>
Field<S> number_field(T S::*member) {
    return {[member](S& s, const std::string& text) { s.*member = parse_number<T>("", text); },
            [member](const S& s, nlohmann::json& j, const std::string& k) { j[k] = s.*member; }};
}

template <class S>
Field<S> toggle_field(Toggle S::*member) {
    return {[member](S& s, const std::string& text) { s.*member = toggle_from_string(text); },
            [member](const S& s, nlohmann::json& j, const std::string& k) { j[k] = to_string(s.*member); }};
}

const std::map<std::string, Field<PhotonSettings>>& photon_fields() {
    static const std::map<std::string, Field<PhotonSettings>> f = {
        {"global_photons", number_field(&PhotonSettings::global_photons)},
        {"caustic_photons", number_field(&PhotonSettings::caustic_photons)},
        {"max_depth", number_field(&PhotonSettings::max_depth)},
        {"global_k", number_field(&PhotonSettings::global_k)},
        {"global_radius", number_field(&PhotonSettings::global_radius)},
        {"irradiance_stride", number_field(&PhotonSettings::irradiance_stride)},
        {"seed", number_field(&PhotonSettings::seed)},
        {"energy_compensation", number_field(&PhotonSettings::energy_compensation)},
        {"caustics", toggle_field(&PhotonSettings::caustics)},
        {"global_map", toggle_field(&PhotonSettings::global_map)},
    };
    return f;
}

const std::map<std::string, Field<RenderSettings>>& render_fields() {
    static const std::map<std::string, Field<RenderSettings>> f = {
        {"width", number_field(&RenderSettings::width)},
        {"height", number_field(&RenderSettings::height)},
        {"spp", number_field(&RenderSettings::spp)},
        {"max_spp", number_field(&RenderSettings::max_spp)},
        {"adaptive_error", number_field(&RenderSettings::adaptive_error)},
        {"gather_rays", number_field(&RenderSettings::gather_rays)},
        {"area_samples", number_field(&RenderSettings::area_samples)},
        {"caustic_k", number_field(&RenderSettings::caustic_k)},
        {"caustic_radius", number_field(&RenderSettings::caustic_radius)},
        {"glossy_samples", number_field(&RenderSettings::glossy_samples)},
        {"max_specular_depth", number_field(&RenderSettings::max_specular_depth)},
        {"seed", number_field(&RenderSettings::seed)},
    };
    return f;
}

template <class S>
bool set_from_table(const std::map<std::string, Field<S>>& table, S& s, const std::string& key,
                    const std::string& value) {
    const auto it = table.find(key);
    if (it == table.end()) return false;
    try {
        it->second.parse(s, value);
    } catch (const SettingsError& e) {
        std::string msg = e.what();
        if (msg.rfind(": ", 0) == 0) msg = msg.substr(2); // parse_number had no key to name
        throw SettingsError(key, key + ": " + msg);
    }
    return true;
}

template <class S>
std::string dump(const std::map<std::string, Field<S>>& table, const S& s) {
    nlohmann::json j = nlohmann::json::object();
    for (const auto& [k, f] : table) f.dump(s, j, k);
    return j.dump();
}

template <class S>
S load(const std::map<std::string, Field<S>>& table, const std::string& text, const char* what) {
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(text);
    } catch (const std::exception& e) {
        throw SettingsError(std::string(what) + ": invalid JSON: " + e.what());
    }
    if (!j.is_object()) throw SettingsError(std::string(what) + ": expected a JSON object");
    S s;
    for (const auto& [k, v] : j.items()) {
        const std::string text_value = v.is_string() ? v.template get<std::string>() : v.dump();
        if (!set_from_table(table, s, k, text_value))
            throw SettingsError(k, std::string(what) + ": unknown key '" + k + "'");
    }
    return s;
}

template <class S>
std::vector<std::string> names(const std::map<std::string, Field<S>>& table) {
    std::vector<std::string> n;
    for (const auto& [k, f] : table) n.push_back(k);
    return n;
}

} // namespace

std::string to_json(const PhotonSettings& s) { return dump(photon_fields(), s); }
std::string to_json(const RenderSettings& s) { return dump(render_fields(), s); }
PhotonSettings photon_settings_from_json(const std::string& j) { return load(photon_fields(), j, "photon settings"); }
RenderSettings render_settings_from_json(const std::string& j) { return load(render_fields(), j, "render settings"); }
bool set_field(PhotonSettings& s, const std::string& k, const std::string& v) { return set_from_table(photon_fields(), s, k, v); }
bool set_field(RenderSettings& s, const std::string& k, const std::string& v) { return set_from_table(render_fields(), s, k, v); }
std::vector<std::string> photon_setting_names() { return names(photon_fields()); }
std::vector<std::string> render_setting_names() { return names(render_fields()); }

} // namespace pm
