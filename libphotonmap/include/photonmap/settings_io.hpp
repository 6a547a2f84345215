#pragma once
// Settings to and from JSON and key=value text. Keys equal the struct field
// names; an unknown key or an unparsable value is a SettingsError naming it.
#include <photonmap/settings.hpp>
#include <string>
#include <vector>

namespace pm {

std::string to_json(const PhotonSettings& s);
std::string to_json(const RenderSettings& s);
PhotonSettings photon_settings_from_json(const std::string& json);
RenderSettings render_settings_from_json(const std::string& json);

// Sets one field from text (a CLI flag or a query parameter). Returns false
// when `key` is not a field of that struct, so callers can try the other one.
bool set_field(PhotonSettings& s, const std::string& key, const std::string& value);
bool set_field(RenderSettings& s, const std::string& key, const std::string& value);

// The field names, for help texts and unknown-key messages.
std::vector<std::string> photon_setting_names();
std::vector<std::string> render_setting_names();

} // namespace pm
