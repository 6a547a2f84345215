#pragma once
// The flags that shape how the scene is loaded (its lights), shared by
// `render` and `info`: --environment R,G,B | FILE.hdr | FILE.exr,
// --environment-scale S | R,G,B, --no-default-light.
#include <photonmap/scene.hpp>

#include <cstddef>
#include <string>
#include <vector>

namespace pm::cli {

// When args[i] is one of these flags: consumes it (and its value, advancing
// i) into `options` and returns true. Throws SettingsError naming the flag.
bool parse_scene_flag(const std::vector<std::string>& args, std::size_t& i, LoadOptions& options);

// One of these flags with its value ("" for --no-default-light).
void apply_scene_flag(LoadOptions& options, const std::string& flag, const std::string& value);

// Usage lines for these flags.
const char* scene_flags_usage();

} // namespace pm::cli
