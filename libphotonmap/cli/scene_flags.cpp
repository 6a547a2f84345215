#include "scene_flags.hpp"

#include <photonmap/error.hpp>

#include <charconv>
#include <cmath>
#include <optional>

namespace pm::cli {

namespace {

// "2" -> (2,2,2), "1,0.5,0.25" -> that; anything else -> nullopt.
std::optional<glm::vec3> parse_colour(const std::string& text) {
    std::vector<float> parts;
    std::size_t start = 0;
    for (;;) {
        const std::size_t comma = text.find(',', start);
        const std::string part = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
        float v = 0.0f;
        const auto r = std::from_chars(part.data(), part.data() + part.size(), v);
        if (part.empty() || r.ec != std::errc() || r.ptr != part.data() + part.size()) return std::nullopt;
        parts.push_back(v);
        if (comma == std::string::npos) break;
        start = comma + 1;
    }
    if (parts.size() == 1) return glm::vec3(parts[0]);
    if (parts.size() == 3) return glm::vec3(parts[0], parts[1], parts[2]);
    return std::nullopt;
}

glm::vec3 checked_colour(const std::string& flag, const std::string& text) {
    const auto c = parse_colour(text);
    if (!c) throw SettingsError(flag + ": expected S or R,G,B, got '" + text + "'");
    for (int k = 0; k < 3; ++k)
        if (!std::isfinite((*c)[k]) || (*c)[k] < 0.0f) throw SettingsError(flag + ": values must be finite and >= 0");
    return *c;
}

} // namespace

void apply_scene_flag(LoadOptions& options, const std::string& a, const std::string& v) {
    if (a == "--environment") {
        // Three numbers (or one) are a constant radiance; anything else names an image file.
        if (parse_colour(v)) options.environment = Environment::constant(checked_colour(a, v));
        else options.environment = Environment::from_file(v);
    } else if (a == "--environment-scale") {
        const glm::vec3 s = checked_colour(a, v);
        if (!options.environment || !options.environment->has_image())
            throw SettingsError(a + ": give --environment FILE.hdr|FILE.exr before it");
        options.environment->radiance = s;
    } else if (a == "--no-default-light") {
        options.default_light = false;
    } else {
        throw SettingsError("unknown option '" + a + "'");
    }
}

bool parse_scene_flag(const std::vector<std::string>& args, std::size_t& i, LoadOptions& options) {
    const std::string& a = args[i];
    if (a == "--no-default-light") {
        apply_scene_flag(options, a, "");
        return true;
    }
    if (a != "--environment" && a != "--environment-scale") return false;
    if (i + 1 >= args.size()) throw SettingsError(a + ": needs a value");
    apply_scene_flag(options, a, args[++i]);
    return true;
}

const char* scene_flags_usage() {
    return "  --environment R,G,B|FILE     an environment light: a constant radiance (one number: grey)\n"
           "                               or an equirectangular .hdr/.exr image (docs/environment.md)\n"
           "  --environment-scale S|R,G,B  factor on the environment image\n"
           "  --no-default-light           a scene with no light stays black (default: a uniform white\n"
           "                               environment of radiance 1 is added, with a warning)\n";
}

} // namespace pm::cli
