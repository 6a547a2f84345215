#pragma once
// Content hashes (SHA-256 via OpenSSL) that name scenes and camera paths.
#include <photonmap/settings.hpp>

#include <span>
#include <string>
#include <string_view>

namespace pmd {

// Lower-case hex SHA-256 of the bytes.
std::string sha256_hex(std::span<const unsigned char> bytes);
std::string sha256_hex(std::string_view text);

// The scene id: 16 hex digits of SHA-256 over the upload's hash and the
// normalised photon settings, so the same bytes with the same settings always
// get the same id, and any change of either a new one.
// `lighting` (scene_lighting.hpp's lighting_key) joins the key when not empty.
std::string scene_id(std::span<const unsigned char> bytes, const pm::PhotonSettings& settings,
                     const std::string& lighting = "");

// A camera path id: 16 hex digits of SHA-256 over its canonical pose JSON.
std::string path_id(std::string_view canonical_json);

} // namespace pmd
