#include "arguments.hpp"
#include "scene_flags.hpp"

#include <photonmap/error.hpp>
#include <photonmap/frame.hpp>
#include <photonmap/quality.hpp>
#include <photonmap/settings_io.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <sstream>
#include <vector>

namespace pm::cli {

namespace {

using Args = std::vector<std::string>;

// One flag of `photonmap render`: its help line and what it does. The help
// text is generated from this table, so every flag is described.
struct Flag {
    std::string name;
    std::string value;  // metavariable, empty for a switch
    std::string help;
    std::function<void(RenderCommand&, const std::string& flag, const std::string& value)> apply;
};

void set_any(RenderCommand& rc, const std::string& flag, const std::string& field, const std::string& value) {
    try {
        const bool in_photons = set_field(rc.photons, field, value);
        const bool in_render = set_field(rc.render, field, value); // seed lives in both
        if (!in_photons && !in_render) throw SettingsError("unknown setting '" + field + "'");
    } catch (const SettingsError& e) {
        throw SettingsError(e.field().empty() ? field : e.field(), flag + ": " + e.what());
    }
}

// A flag that sets one settings field; its help names the default.
Flag setting(const std::string& name, const std::string& field, const std::string& value, const std::string& help) {
    return {name, value, help, [field](RenderCommand& rc, const std::string& f, const std::string& v) {
                set_any(rc, f, field, v);
            }};
}

glm::vec3 parse_vec3(const std::string& flag, const std::string& v) {
    glm::vec3 out;
    std::istringstream in(v);
    std::string part;
    int n = 0;
    while (std::getline(in, part, ',')) {
        try {
            std::size_t used = 0;
            if (n >= 3) throw std::invalid_argument("");
            out[n] = std::stof(part, &used);
            if (used != part.size() || !std::isfinite(out[n])) throw std::invalid_argument("");
            ++n;
        } catch (const std::exception&) {
            throw SettingsError(flag + ": '" + v + "' is not X,Y,Z (three finite numbers)");
        }
    }
    if (n != 3) throw SettingsError(flag + ": '" + v + "' is not X,Y,Z (three finite numbers)");
    return out;
}

float parse_float(const std::string& flag, const std::string& v, float lo, float hi, const std::string& range) {
    try {
        std::size_t used = 0;
        const float x = std::stof(v, &used);
        if (used != v.size() || !(x > lo && x <= hi)) throw std::invalid_argument("");
        return x;
    } catch (const std::exception&) {
        throw SettingsError(flag + ": '" + v + "' must be a number in " + range);
    }
}

long parse_count(const std::string& flag, const std::string& v, const std::string& what) {
    try {
        std::size_t used = 0;
        const long n = std::stol(v, &used);
        if (used != v.size() || n < 0) throw std::invalid_argument("");
        return n;
    } catch (const std::exception&) {
        throw SettingsError(flag + ": '" + v + "' is not " + what);
    }
}

std::string join(const std::vector<std::string>& v, const char* sep) {
    std::string s;
    for (const std::string& x : v) s += (s.empty() ? "" : sep) + x;
    return s;
}

// The names of both settings structs, each once (seed is in both: --set seed=N sets both).
std::vector<std::string> all_setting_names() {
    std::vector<std::string> names = photon_setting_names();
    for (const std::string& n : render_setting_names())
        if (std::find(names.begin(), names.end(), n) == names.end()) names.push_back(n);
    return names;
}

const std::vector<std::pair<std::string, std::vector<Flag>>>& render_flags() {
    const PhotonSettings p;
    const RenderSettings r;
    auto d = [](auto v) { return " (default " + std::to_string(v) + ")"; };
    static const std::vector<std::pair<std::string, std::vector<Flag>>> groups = {
        {"Output (checked before rendering: an unwritable path or unknown layer exits 64 at once)",
         {
             {"--out", "F.exr", "multi-layer EXR of every present layer (default: <scene stem>.exr here)",
              [](RenderCommand& rc, auto&, auto& v) { rc.out_exr = v; }},
             {"--png", "F.png", "8-bit sRGB PNG of one layer (default: the EXR's name with .png)",
              [](RenderCommand& rc, auto&, auto& v) { rc.out_png = v; }},
             {"--no-png", "", "write no PNG", [](RenderCommand& rc, auto&, auto&) { rc.write_png = false; }},
             {"--png-layer", "L", "layer in the PNG (default combined): " + layer_names() +
                                      "; one the scene does not call for exits 64 before rendering",
              [](RenderCommand& rc, auto& f, auto& v) {
                  if (!layer_from_string(v))
                      throw SettingsError(f + ": unknown layer '" + v + "' (one of " + layer_names() + ")");
                  rc.png_layer = v;
              }},
             {"--exposure", "X", "PNG exposure: linear values are multiplied by X first (default 1)",
              [](RenderCommand& rc, auto& f, auto& v) { rc.png.exposure = parse_float(f, v, 0.0f, 1e6f, "(0, 1e6]"); }},
             {"--tonemap", "clip|aces", "PNG tone curve: clip at 1 (default) or aces, a filmic curve that rolls "
                                        "highlights off instead of burning them out (docs/cli.md)",
              [](RenderCommand& rc, auto& f, auto& v) {
                  try {
                      rc.png.tone = tone_curve_from_string(v);
                  } catch (const SettingsError& e) {
                      throw SettingsError(f + ": " + e.what());
                  }
              }},
             {"--half", "", "EXR channels as 16-bit half floats (depth Z stays 32-bit)",
              [](RenderCommand& rc, auto&, auto&) { rc.exr.half = true; }},
             {"--aux", "", "also write albedo.RGB, normal.XYZ and Z (camera depth) to the EXR, for compositing "
                           "and denoisers",
              [](RenderCommand& rc, auto&, auto&) { rc.aux = true; }},
             {"--quiet", "", "print nothing on success (errors still go to stderr)",
              [](RenderCommand& rc, auto&, auto&) { rc.quiet = true; }},
         }},
        {"Camera",
         {
             {"--camera", "N", "camera N of the file (default 0; without cameras, 0 frames the scene)",
              [](RenderCommand& rc, auto& f, auto& v) { rc.camera = std::size_t(parse_count(f, v, "a camera index")); }},
             {"--eye", "X,Y,Z", "a camera at this point instead (needs --target)",
              [](RenderCommand& rc, auto& f, auto& v) { rc.look.eye = parse_vec3(f, v); }},
             {"--target", "X,Y,Z", "the point --eye looks at",
              [](RenderCommand& rc, auto& f, auto& v) { rc.look.target = parse_vec3(f, v); }},
             {"--up", "X,Y,Z", "up direction with --eye (default 0,1,0)",
              [](RenderCommand& rc, auto& f, auto& v) { rc.look.up = parse_vec3(f, v); }},
             {"--path", "keys.json", "a camera path ({\"keyframes\":[...],\"frames\":N} or {\"poses\":[...]}): "
                                     "every frame from one set of maps, written as OUT_0000.exr ...",
              [](RenderCommand& rc, auto&, auto& v) { rc.path = v; }},
             {"--yfov", "RAD", "vertical field of view in radians, in (0, pi) (default: the camera's; "
                               "0.8 with --eye)",
              [](RenderCommand& rc, auto& f, auto& v) { rc.look.yfov = parse_float(f, v, 0.0f, 3.14159f, "(0, pi)"); }},
         }},
        {"Image",
         {
             {"--quality", "P", "preset " + join(quality_names(), "|") +
                                    " for photon counts, spp and gather rays; other flags override it",
              [](RenderCommand&, auto&, auto&) {}}, // applied first, wherever it appears
             setting("--width", "width", "N", "image width in pixels" + d(r.width)),
             setting("--height", "height", "N", "image height in pixels" + d(r.height)),
             setting("--spp", "spp", "N", "stratified camera samples per pixel" + d(r.spp)),
             setting("--gather-rays", "gather_rays", "N", "final-gather rays per camera sample" + d(r.gather_rays)),
             setting("--area-samples", "area_samples", "N",
                     "shadow rays per area light per camera sample" + d(r.area_samples)),
             setting("--caustic-k", "caustic_k", "N", "photons in each caustic estimate" + d(r.caustic_k)),
         }},
        {"Photon maps",
         {
             setting("--global-photons", "global_photons", "N",
                     "photons emitted for the global map" + d(p.global_photons)),
             setting("--caustic-photons", "caustic_photons", "N",
                     "photons emitted for the caustic map" + d(p.caustic_photons)),
             setting("--global-k", "global_k", "N",
                     "photons in each precomputed irradiance estimate" + d(p.global_k)),
             setting("--max-depth", "max_depth", "N", "bounces per photon path" + d(p.max_depth)),
             setting("--caustics", "caustics", "auto|on|off",
                     "build the caustic map: auto follows the scene analysis (default auto)"),
             setting("--global-map", "global_map", "auto|on|off", "build the global map (default auto)"),
             setting("--seed", "seed", "N", "seed of photons and camera samples" + d(p.seed)),
             {"--set", "KEY=VALUE", "any settings field, e.g. --set caustic_radius=0.01 (fields: " +
                                        join(all_setting_names(), ", ") + ")",
              [](RenderCommand& rc, auto& f, auto& kv) {
                  const auto eq = kv.find('=');
                  if (eq == std::string::npos) throw SettingsError(f + ": expected KEY=VALUE, got '" + kv + "'");
                  set_any(rc, f, kv.substr(0, eq), kv.substr(eq + 1));
              }},
             {"--threads", "N", "worker threads (default 0 = all cores)",
              [](RenderCommand& rc, auto& f, auto& v) {
                  rc.threads.threads = int(parse_count(f, v, "a thread count"));
              }},
         }},
        {"Lights (docs/environment.md)",
         {
             {"--environment", "R,G,B|FILE", "an environment light around the scene: a constant radiance "
                                             "(one number: grey) or an equirectangular .hdr/.exr image",
              [](RenderCommand& rc, auto& f, auto& v) { apply_scene_flag(rc.load, f, v); }},
             {"--environment-scale", "S|R,G,B", "factor on the environment image",
              [](RenderCommand& rc, auto& f, auto& v) { apply_scene_flag(rc.load, f, v); }},
             {"--no-default-light", "", "a scene with no light stays black (default: it gets a uniform white "
                                        "environment of radiance 1, with a warning)",
              [](RenderCommand& rc, auto& f, auto&) { apply_scene_flag(rc.load, f, ""); }},
         }},
        {"Cost and accuracy (docs/cost-model.md)",
         {
             {"--estimate", "", "print the predicted build and frame cost and RMSE, then exit without "
                                "rendering",
              [](RenderCommand& rc, auto&, auto&) { rc.estimate_only = true; }},
             {"--target-error", "E", "add rounds of samples until the frame's estimated RMSE is at most E",
              [](RenderCommand& rc, auto& f, auto& v) { rc.target_error = parse_float(f, v, 0.0f, 1e6f, "(0, 1e6]"); }},
             {"--time-budget", "S", "stop adding rounds when the next would end past S seconds of rendering",
              [](RenderCommand& rc, auto& f, auto& v) { rc.time_budget = parse_float(f, v, 0.0f, 1e6f, "(0, 1e6]"); }},
             {"--passes", "N", "with --quality converge: at most N progressive passes (default: until "
                               "--time-budget or --target-error; without any, a budget of 120 s)",
              [](RenderCommand& rc, auto& f, auto& v) { 
                  const long n = parse_count(f, v, "a pass count of at least 1");
                  if (n < 1 || n > 1'000'000) throw SettingsError(f + ": '" + v + "' is not a pass count in [1, 1000000]");
                  rc.passes = int(n);
              }},
         }},
        {"Comparison",
         {
             {"--reference", "REF.exr", "print RMSE and relative MSE of combined against this EXR",
              [](RenderCommand& rc, auto&, auto& v) { rc.reference = v; }},
             {"--regions", "R.json", "with --reference: per-region means and RMSE from regions.json",
              [](RenderCommand& rc, auto&, auto& v) { rc.regions = v; }},
         }},
    };
    return groups;
}

const Flag* find_flag(const std::string& name) {
    for (const auto& [group, flags] : render_flags())
        for (const Flag& f : flags)
            if (f.name == name) return &f;
    return nullptr;
}

constexpr std::size_t kHelpIndent = 26, kHelpWidth = 100;

// Word-wraps a help text to kHelpWidth columns, continuation lines indented.
std::string wrap(const std::string& text) {
    std::istringstream words(text);
    std::string out, word;
    std::size_t col = kHelpIndent;
    while (words >> word) {
        if (col > kHelpIndent && col + 1 + word.size() > kHelpWidth) {
            out += "\n" + std::string(kHelpIndent, ' ');
            col = kHelpIndent;
        } else if (col > kHelpIndent) {
            out += ' ';
            ++col;
        }
        out += word;
        col += word.size();
    }
    return out;
}

bool is_help(const std::string& a) { return a == "--help" || a == "-h"; }

} // namespace

std::string usage() {
    return R"(usage:
  photonmap render SCENE [options]   render a glTF/GLB scene to EXR + PNG
  photonmap info SCENE [options]     lights, materials and the effects the scene calls for
  photonmap help [COMMAND]           this text, or every option of one command
  photonmap --version

`photonmap render --help` and `photonmap info --help` describe every option.
Exit codes: 0 ok, 2 bad scene, 64 bad arguments, 130 interrupted (Ctrl-C), 1 anything else.
)";
}

std::string command_help(const std::string& command) {
    if (command == "info")
        return "usage: photonmap info SCENE [--environment R,G,B|FILE] [--environment-scale S] [--no-default-light]\n\n"
               "Prints the scene's size, its warnings, every light (type, emitted power in W), every material\n"
               "(name, the method's d/s/t weights at normal incidence, roughness, metallic, base colour, IOR,\n"
               "transmission, emission) and the effects analysis that decides which photon maps and layers\n"
               "a render builds.\n\n" +
               std::string(scene_flags_usage());
    if (command != "render") throw SettingsError("help: unknown command '" + command + "' (render, info)");
    std::string out = "usage: photonmap render SCENE [options]\n\n"
                      "Renders SCENE (.gltf or .glb) with photon mapping: a multi-layer EXR and a PNG.\n"
                      "Ctrl-C cancels cleanly: nothing is written, exit 130.\n";
    for (const auto& [group, flags] : render_flags()) {
        out += "\n" + group + ":\n";
        for (const Flag& f : flags) {
            const std::string lhs = "  " + f.name + (f.value.empty() ? "" : " " + f.value);
            out += lhs + (lhs.size() < kHelpIndent ? std::string(kHelpIndent - lhs.size(), ' ')
                                                   : "\n" + std::string(kHelpIndent, ' ')) +
                   wrap(f.help) + "\n";
        }
    }
    return out;
}

Command parse_arguments(int argc, char** argv) {
    Command cmd;
    const Args args(argv + 1, argv + argc);
    if (args.empty()) throw SettingsError("no command given\n" + usage());
    if (is_help(args[0]) || args[0] == "help") {
        cmd.help = args.size() > 1 ? command_help(args[1]) : usage();
        return cmd;
    }
    if (args[0] == "--version") {
        cmd.version = true;
        return cmd;
    }
    for (std::size_t i = 1; i < args.size(); ++i)
        if (is_help(args[i]) && (args[0] == "render" || args[0] == "info")) {
            cmd.help = command_help(args[0]);
            return cmd;
        }
    if (args[0] == "info") {
        InfoCommand ic;
        for (std::size_t i = 1; i < args.size(); ++i) {
            if (parse_scene_flag(args, i, ic.load)) continue; // --environment, --no-default-light
            if (!ic.scene.empty() || args[i].starts_with("-"))
                throw SettingsError("info takes exactly one SCENE (photonmap info --help)");
            ic.scene = args[i];
        }
        if (ic.scene.empty()) throw SettingsError("info takes exactly one SCENE (photonmap info --help)");
        cmd.info = ic;
        return cmd;
    }
    if (args[0] != "render") throw SettingsError("unknown command '" + args[0] + "'\n" + usage());

    RenderCommand rc;
    // A preset sets the baseline wherever --quality appears; other flags override it.
    for (std::size_t i = 1; i + 1 < args.size(); ++i)
        if (args[i] == "--quality") {
            apply_quality(args[i + 1], rc.photons, rc.render);
            rc.progressive = is_progressive_quality(args[i + 1]);
        }
    for (std::size_t i = 1; i < args.size(); ++i) {
        const std::string& a = args[i];
        if (const Flag* f = find_flag(a)) {
            std::string value;
            if (!f->value.empty()) {
                if (i + 1 >= args.size()) throw SettingsError(a + ": needs a value (" + f->value + ")");
                value = args[++i];
            }
            f->apply(rc, a, value);
        } else if (a == "--k") {
            throw SettingsError("--k was split into --global-k and --caustic-k");
        } else if (!a.empty() && a[0] == '-') {
            throw SettingsError("unknown option '" + a + "' (photonmap render --help lists them)");
        } else if (rc.scene.empty()) {
            rc.scene = a;
        } else {
            throw SettingsError("unexpected argument '" + a + "'");
        }
    }
    if (rc.scene.empty()) throw SettingsError("render: no SCENE given (photonmap render --help)");
    if ((rc.look.eye.has_value()) != (rc.look.target.has_value()))
        throw SettingsError("--eye and --target go together");
    if (rc.look.up && !rc.look.eye) throw SettingsError("--up needs --eye and --target");
    if (rc.passes > 0 && !rc.progressive) throw SettingsError("--passes needs --quality converge");
    if (rc.progressive && !rc.path.empty())
        throw SettingsError("--quality converge renders one frame; --path renders each pose once (use another quality)");
    validate(rc.photons);
    validate(rc.render);
    cmd.render = rc;
    return cmd;
}

} // namespace pm::cli
