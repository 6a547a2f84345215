#include "query_params.hpp"

#include "scene_lighting.hpp"

#include <algorithm>

#include <photonmap/error.hpp>
#include <photonmap/quality.hpp>
#include <photonmap/settings_io.hpp>

#include <charconv>
#include <cmath>
#include <optional>
#include <set>
#include <string_view>
#include <vector>

namespace pmd {

namespace {

// Refuses a parameter given twice: which one wins would be a guess.
void check_unique(const QueryParams& query) {
    std::set<std::string> seen;
    for (const auto& [k, v] : query)
        if (!seen.insert(k).second) throw QueryError(k, k + ": given more than once");
}

double parse_double(const std::string& parameter, const std::string& text) {
    double v = 0.0;
    const char* end = text.data() + text.size();
    const auto r = std::from_chars(text.data(), end, v);
    if (text.empty() || r.ec != std::errc() || r.ptr != end || !std::isfinite(v))
        throw QueryError(parameter, parameter + ": '" + text + "' is not a finite number");
    return v;
}

std::size_t parse_index(const std::string& parameter, const std::string& text) {
    unsigned long long v = 0;
    const char* end = text.data() + text.size();
    const auto r = std::from_chars(text.data(), end, v);
    if (text.empty() || r.ec != std::errc() || r.ptr != end || v > 1'000'000)
        throw QueryError(parameter, parameter + ": '" + text + "' is not an index");
    return std::size_t(v);
}

template <class Settings>
void validate_settings(const Settings& s) {
    try {
        pm::validate(s);
    } catch (const pm::SettingsError& e) {
        throw QueryError(e.field(), e.what());
    }
}

// A preset is the baseline wherever `quality` appears; explicit parameters
// override it. Frames also take `converge` (true returned): the default
// preset's settings, refined pass by pass.
bool apply_preset(const QueryParams& query, pm::PhotonSettings& photons, pm::RenderSettings& render,
                  bool converge_allowed = false) {
    bool converge = false;
    for (const auto& [key, value] : query) {
        if (key != "quality") continue;
        if (pm::is_progressive_quality(value)) {
            // An upload builds one set of maps: its passes belong to frames.
            if (!converge_allowed)
                throw QueryError(key, "quality: '" + value + "' refines frames pass by pass; an upload's maps take "
                                      "preview, default or final");
            converge = true;
            pm::apply_quality(value, photons, render);
            continue;
        }
        try {
            pm::apply_quality(value, photons, render);
        } catch (const pm::SettingsError& e) {
            throw QueryError(key, e.what());
        }
    }
    return converge;
}

bool parse_switch(const std::string& parameter, const std::string& text) {
    if (text == "1" || text == "true" || text == "on") return true;
    if (text == "0" || text == "false" || text == "off") return false;
    throw QueryError(parameter, parameter + ": must be 1 or 0 (true/false, on/off), got '" + text + "'");
}

int hex_digit(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

std::string url_decode(std::string_view s) {
    std::string out;
    out.reserve(s.size());
    for (std::size_t i = 0; i < s.size(); ++i) {
        if (s[i] == '+') out += ' ';
        else if (s[i] == '%' && i + 2 < s.size() && hex_digit(s[i + 1]) >= 0 &&
                 hex_digit(s[i + 2]) >= 0) {
            out += char(hex_digit(s[i + 1]) * 16 + hex_digit(s[i + 2]));
            i += 2;
        } else out += s[i];
    }
    return out;
}

} // namespace

pm::PixelRegion parse_region(const std::string& parameter, const std::string& text) {
    int v[4] = {0, 0, 0, 0};
    std::size_t start = 0;
    for (int i = 0; i < 4; ++i) {
        const std::size_t comma = text.find(',', start);
        const bool last = i == 3;
        if (last != (comma == std::string::npos))
            throw QueryError(parameter, parameter + ": expected four integers x0,y0,x1,y1, got '" + text + "'");
        const std::string part = text.substr(start, last ? std::string::npos : comma - start);
        v[i] = int(parse_index(parameter, part)); // non-negative, at most 1e6
        start = comma + 1;
    }
    const pm::PixelRegion r{v[0], v[1], v[2], v[3]};
    if (r.x0 >= r.x1 || r.y0 >= r.y1)
        throw QueryError(parameter, parameter + ": '" + text + "' is empty (need x0 < x1 and y0 < y1)");
    return r;
}

QueryParams parse_query_string(std::string_view text) {
    QueryParams out;
    std::size_t start = 0;
    while (start <= text.size()) {
        std::size_t amp = text.find('&', start);
        if (amp == std::string_view::npos) amp = text.size();
        const std::string_view kv = text.substr(start, amp - start);
        if (!kv.empty()) {
            const std::size_t eq = kv.find('=');
            out.emplace_back(url_decode(kv.substr(0, eq)),
                             eq == std::string_view::npos ? std::string() : url_decode(kv.substr(eq + 1)));
        }
        start = amp + 1;
    }
    return out;
}

glm::vec3 parse_vec3(const std::string& parameter, const std::string& text) {
    glm::vec3 v(0.0f);
    std::size_t start = 0;
    for (int i = 0; i < 3; ++i) {
        const std::size_t comma = text.find(',', start);
        const bool last = i == 2;
        if (last != (comma == std::string::npos))
            throw QueryError(parameter, parameter + ": expected three numbers x,y,z, got '" + text + "'");
        const std::string part = text.substr(start, last ? std::string::npos : comma - start);
        const double d = parse_double(parameter, part);
        if (std::fabs(d) > 1e30) throw QueryError(parameter, parameter + ": component out of range");
        v[i] = float(d);
        start = comma + 1;
    }
    return v;
}

pm::PhotonSettings parse_photon_query(const QueryParams& query, const Limits& limits) {
    check_unique(query);
    pm::PhotonSettings s;
    pm::RenderSettings unused;
    apply_preset(query, s, unused);
    for (const auto& [key, value] : query) {
        if (key == "quality" || key == "name" || is_lighting_parameter(key)) continue; // scene_lighting.hpp
        bool known = false;
        try {
            known = pm::set_field(s, key, value);
        } catch (const pm::SettingsError& e) {
            throw QueryError(key, e.what());
        }
        if (!known) {
            std::string names;
            for (const std::string& n : pm::photon_setting_names()) names += (names.empty() ? "" : ", ") + n;
            throw QueryError(key, "unknown parameter '" + key + "' (name, quality, environment, default_light, " +
                                      names + ")");
        }
    }
    validate_settings(s);
    for (const auto& [name, value] : {std::pair{"global_photons", s.global_photons},
                                      std::pair{"caustic_photons", s.caustic_photons}})
        if (value > limits.max_photons)
            throw QueryError(name, std::string(name) + ": " + std::to_string(value) + " exceeds the limit of " +
                                       std::to_string(limits.max_photons) + " photons (--max-photons)");
    return s;
}

namespace {

// The code points of a well-formed UTF-8 string (no overlong forms, no
// surrogates, at most U+10FFFF); nullopt for anything else.
std::optional<std::vector<char32_t>> decode_utf8(std::string_view s) {
    std::vector<char32_t> out;
    for (std::size_t i = 0; i < s.size();) {
        const unsigned char c = static_cast<unsigned char>(s[i]);
        int n = 0;
        char32_t cp = 0, min = 0;
        if (c < 0x80) { cp = c; n = 0; }
        else if ((c & 0xE0) == 0xC0) { cp = c & 0x1F; n = 1; min = 0x80; }
        else if ((c & 0xF0) == 0xE0) { cp = c & 0x0F; n = 2; min = 0x800; }
        else if ((c & 0xF8) == 0xF0) { cp = c & 0x07; n = 3; min = 0x10000; }
        else return std::nullopt;
        if (i + std::size_t(n) + 1 > s.size()) return std::nullopt;
        for (int k = 1; k <= n; ++k) {
            const unsigned char d = static_cast<unsigned char>(s[i + std::size_t(k)]);
            if ((d & 0xC0) != 0x80) return std::nullopt;
            cp = (cp << 6) | (d & 0x3F);
        }
        if (cp < min || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return std::nullopt;
        out.push_back(cp);
        i += std::size_t(n) + 1;
    }
    return out;
}

// Code points a name must not hold: C0 and C1 controls (NEL is U+0085), line
// and paragraph separators, and the bidirectional marks, embeddings,
// overrides and isolates that make a name display as another.
bool forbidden_in_name(char32_t c) {
    return c < 0x20 || (c >= 0x7F && c <= 0x9F) || c == 0x061C || c == 0x200E || c == 0x200F ||
           (c >= 0x2028 && c <= 0x202E) || (c >= 0x2066 && c <= 0x2069) || c == 0xFEFF;
}

} // namespace

std::string parse_scene_name(const QueryParams& query) {
    for (const auto& [key, value] : query) {
        if (key != "name") continue;
        if (value.size() > 200) throw QueryError(key, "name: longer than 200 bytes");
        const std::optional<std::vector<char32_t>> points = decode_utf8(value);
        if (!points) throw QueryError(key, "name: not valid UTF-8");
        for (const char32_t c : *points)
            if (forbidden_in_name(c))
                throw QueryError(key, "name: control characters, line separators and bidirectional "
                                      "overrides are not allowed");
        return value;
    }
    return "";
}

FrameQuery parse_frame_query(const QueryParams& query, const Limits& limits, bool camera_allowed) {
    check_unique(query);
    FrameQuery q;
    bool has_camera_index = false, has_eye = false, has_target = false, has_up = false, has_yfov = false;
    LookAtCamera look;
    pm::PhotonSettings unused;
    q.converge = apply_preset(query, unused, q.render, true);
    bool has_budget = false, has_max_passes = false;
    for (const auto& [key, value] : query) {
        if (key == "quality") continue;
        const bool camera_param = key == "camera" || key == "eye" || key == "target" || key == "up" || key == "yfov";
        if (camera_param && !camera_allowed)
            throw QueryError(key, key + ": a path frame takes its camera from the path");
        if (key == "camera") {
            q.camera = SceneCamera{parse_index(key, value)};
            has_camera_index = true;
        } else if (key == "eye") {
            look.eye = parse_vec3(key, value);
            has_eye = true;
        } else if (key == "target") {
            look.target = parse_vec3(key, value);
            has_target = true;
        } else if (key == "up") {
            look.up = parse_vec3(key, value);
            has_up = true;
        } else if (key == "yfov") {
            const double y = parse_double(key, value);
            if (!(y > 0.0 && y < 3.14159)) throw QueryError(key, "yfov: must be in (0, pi) radians");
            look.yfov = float(y);
            has_yfov = true;
        } else if (key == "layer") {
            const auto layer = pm::layer_from_string(value);
            if (!layer)
                throw QueryError(key, "layer: unknown layer '" + value +
                                          "' (" + pm::layer_names() + ")");
            q.layer = *layer;
        } else if (key == "format") {
            if (value == "png") q.format = ImageFormat::png;
            else if (value == "exr") q.format = ImageFormat::exr;
            else throw QueryError(key, "format: unknown format '" + value + "' (png, exr)");
        } else if (key == "exposure") {
            const double e = parse_double(key, value);
            if (!(e > 0.0 && e <= 1e6)) throw QueryError(key, "exposure: must be in (0, 1e6]");
            q.exposure = float(e);
        } else if (key == "tonemap") {
            try {
                q.tone = pm::tone_curve_from_string(value);
            } catch (const pm::SettingsError& e) {
                throw QueryError(key, std::string("tonemap: ") + e.what());
            }
        } else if (key == "aux") {
            if (value != "on" && value != "off") throw QueryError(key, "aux: must be on or off");
            q.aux_layers = value == "on";
        } else if (key == "region") {
            q.region = parse_region(key, value);
        } else if (key == "target_error") {
            const double e = parse_double(key, value);
            if (!(e > 0.0 && e <= 1e6)) throw QueryError(key, "target_error: must be an RMSE in (0, 1e6]");
            q.target_error = e;
        } else if (key == "time_budget") {
            const double t = parse_double(key, value);
            if (!(t > 0.0 && t <= 1e6)) throw QueryError(key, "time_budget: must be in (0, 1e6] seconds");
            q.time_budget = t;
            has_budget = true;
        } else if (key == "progressive") {
            q.progressive = parse_switch(key, value);
        } else if (key == "max_passes") {
            const std::size_t n = parse_index(key, value);
            if (n < 1 || n > 100'000) throw QueryError(key, "max_passes: must be in [1, 100000]");
            q.max_passes = int(n);
            has_max_passes = true;
        } else if (key == "wait") {
            const double w = parse_double(key, value);
            if (w < 0.0) throw QueryError(key, "wait: must be >= 0 seconds");
            q.wait_seconds = w;
        } else {
            bool known = false;
            try {
                known = pm::set_field(q.render, key, value);
            } catch (const pm::SettingsError& e) {
                throw QueryError(key, e.what());
            }
            if (!known) {
                std::string names;
                for (const std::string& n : pm::render_setting_names()) names += (names.empty() ? "" : ", ") + n;
                throw QueryError(key, "unknown parameter '" + key + "' (camera, eye, target, up, yfov, layer, "
                                      "format, exposure, tonemap, aux, wait, region, quality, target_error, time_budget, "
                                      "progressive, max_passes, " +
                                      names + ")");
            }
        }
    }

    if (q.progressive || q.converge) {
        // A path's frames are many short requests; passes belong to one view.
        if (!camera_allowed)
            throw QueryError(q.progressive ? "progressive" : "quality",
                             std::string(q.progressive ? "progressive" : "quality=converge") +
                                 ": only for /v1/scenes/{id}/frame, not a path's frames");
        if (!has_budget) q.time_budget = kDefaultProgressiveSeconds;
        q.time_budget = std::min(q.time_budget, limits.max_progressive_seconds);
    } else if (has_max_passes) {
        throw QueryError("max_passes", "max_passes: only with progressive=1 or quality=converge");
    }

    // The camera: the scene's camera N, or a look-at pose, never both.
    const bool any_look = has_eye || has_target || has_up || has_yfov;
    if (any_look && has_camera_index) throw QueryError("camera", "camera: give either camera=N or eye/target, not both");
    if (any_look) {
        if (!has_eye) throw QueryError("eye", "eye: required with target/up/yfov");
        if (!has_target) throw QueryError("target", "target: required with eye");
        q.camera = look;
    }

    validate_settings(q.render);
    if (q.region) {
        const pm::PixelRegion& r = *q.region;
        if (r.x1 > q.render.width || r.y1 > q.render.height)
            throw QueryError("region", "region: " + std::to_string(r.x0) + "," + std::to_string(r.y0) + "," +
                                           std::to_string(r.x1) + "," + std::to_string(r.y1) + " reaches outside the " +
                                           std::to_string(q.render.width) + "x" + std::to_string(q.render.height) +
                                           " frame");
    }
    // The pixels rendered: a region's, so one big frame can be split into tiles.
    const std::uint64_t pixels = q.region ? std::uint64_t(q.region->width()) * std::uint64_t(q.region->height())
                                          : std::uint64_t(q.render.width) * std::uint64_t(q.render.height);
    if (pixels > limits.max_pixels)
        throw QueryError(q.region ? "region" : "width",
                         std::string(q.region ? "the region's " : "") + "width x height = " + std::to_string(pixels) +
                             " exceeds the limit of " + std::to_string(limits.max_pixels) + " pixels (--max-pixels)");
    if (q.render.spp > limits.max_spp)
        throw QueryError("spp", "spp: " + std::to_string(q.render.spp) + " exceeds the limit of " +
                                    std::to_string(limits.max_spp) + " (--max-spp)");
    // The adaptive pass's ceiling (17 by default) is capped at --max-spp
    // rather than refused: a request within the spp limit stays valid.
    q.render.max_spp = std::min(q.render.max_spp, limits.max_spp);
    if (q.wait_seconds > limits.max_wait_seconds) q.wait_seconds = limits.max_wait_seconds;
    return q;
}

} // namespace pmd
