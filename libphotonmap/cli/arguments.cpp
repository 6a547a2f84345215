#include "arguments.hpp"

#include <photonmap/error.hpp>
#include <photonmap/quality.hpp>
#include <photonmap/settings_io.hpp>

#include <map>
#include <vector>

namespace pm::cli {

namespace {

// Flags spelled for people, mapped onto settings fields (photon first, then render).
const std::map<std::string, std::vector<std::string>> kFlagFields = {
    {"--width", {"width"}},
    {"--height", {"height"}},
    {"--spp", {"spp"}},
    {"--global-photons", {"global_photons"}},
    {"--caustic-photons", {"caustic_photons"}},
    {"--k", {"global_k", "caustic_k"}},
    {"--gather-rays", {"gather_rays"}},
    {"--area-samples", {"area_samples"}},
    {"--max-depth", {"max_depth"}},
    {"--caustics", {"caustics"}},
    {"--global-map", {"global_map"}},
    {"--seed", {"seed"}},
};

void set_any(RenderCommand& rc, const std::string& flag, const std::string& field, const std::string& value) {
    try {
        const bool in_photons = set_field(rc.photons, field, value);
        const bool in_render = set_field(rc.render, field, value); // seed lives in both
        if (!in_photons && !in_render) throw SettingsError("unknown setting '" + field + "'");
    } catch (const SettingsError& e) {
        throw SettingsError(flag + ": " + e.what());
    }
}

} // namespace

std::string usage() {
    return R"(usage:
  photonmap render SCENE [--out F.exr] [--png F.png | --no-png] [--png-layer L]
                         [--quality preview|default|final]
                         [--width N] [--height N] [--spp N] [--camera N]
                         [--global-photons N] [--caustic-photons N] [--k N]
                         [--gather-rays N] [--area-samples N] [--max-depth N]
                         [--caustics auto|on|off] [--global-map auto|on|off]
                         [--seed N] [--threads N] [--set KEY=VALUE]...
                         [--reference REF.exr [--regions regions.json]] [--quiet]
                         [--path keys.json]  a camera path ({"keyframes":[...],"frames":N} or
                                             {"poses":[...]}): one set of maps, frames OUT_0000.exr ...
  photonmap info SCENE       lights, materials and the effects the scene calls for
  photonmap --help | --version

Layers: combined direct specular caustic indirect emitted photons.
--set takes any settings field (see README "Settings"), e.g. --set caustic_radius=0.01.
)";
}

Command parse_arguments(int argc, char** argv) {
    Command cmd;
    std::vector<std::string> args(argv + 1, argv + argc);
    if (args.empty()) throw SettingsError("no command given\n" + usage());
    if (args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
        cmd.help = true;
        return cmd;
    }
    if (args[0] == "--version") {
        cmd.version = true;
        return cmd;
    }
    if (args[0] == "info") {
        if (args.size() != 2) throw SettingsError("info takes exactly one SCENE");
        cmd.info = InfoCommand{args[1]};
        return cmd;
    }
    if (args[0] != "render") throw SettingsError("unknown command '" + args[0] + "'\n" + usage());

    RenderCommand rc;
    // A preset sets the baseline wherever --quality appears; other flags override it.
    for (std::size_t i = 1; i + 1 < args.size(); ++i)
        if (args[i] == "--quality") apply_quality(args[i + 1], rc.photons, rc.render);
    for (std::size_t i = 1; i < args.size(); ++i) {
        const std::string& a = args[i];
        auto value = [&]() -> const std::string& {
            if (i + 1 >= args.size()) throw SettingsError(a + ": needs a value");
            return args[++i];
        };
        if (a == "--out") rc.out_exr = value();
        else if (a == "--png") rc.out_png = value();
        else if (a == "--no-png") rc.write_png = false;
        else if (a == "--png-layer") rc.png_layer = value();
        else if (a == "--reference") rc.reference = value();
        else if (a == "--regions") rc.regions = value();
        else if (a == "--path") rc.path = value();
        else if (a == "--quiet") rc.quiet = true;
        else if (a == "--quality") value(); // applied above
        else if (a == "--camera") {
            const std::string& v = value();
            try {
                std::size_t used = 0;
                const long n = std::stol(v, &used);
                if (used != v.size() || n < 0) throw std::invalid_argument("");
                rc.camera = std::size_t(n);
            } catch (const std::exception&) {
                throw SettingsError("--camera: '" + v + "' is not a camera index");
            }
        } else if (a == "--threads") {
            const std::string& v = value();
            try {
                std::size_t used = 0;
                rc.threads.threads = std::stoi(v, &used);
                if (used != v.size() || rc.threads.threads < 0) throw std::invalid_argument("");
            } catch (const std::exception&) {
                throw SettingsError("--threads: '" + v + "' is not a thread count");
            }
        } else if (a == "--set") {
            const std::string& kv = value();
            const auto eq = kv.find('=');
            if (eq == std::string::npos) throw SettingsError("--set: expected KEY=VALUE, got '" + kv + "'");
            set_any(rc, "--set", kv.substr(0, eq), kv.substr(eq + 1));
        } else if (const auto it = kFlagFields.find(a); it != kFlagFields.end()) {
            const std::string& v = value();
            for (const std::string& field : it->second) set_any(rc, a, field, v);
        } else if (!a.empty() && a[0] == '-') {
            throw SettingsError("unknown option '" + a + "'\n" + usage());
        } else if (rc.scene.empty()) {
            rc.scene = a;
        } else {
            throw SettingsError("unexpected argument '" + a + "'");
        }
    }
    if (rc.scene.empty()) throw SettingsError("render: no SCENE given\n" + usage());
    validate(rc.photons);
    validate(rc.render);
    cmd.render = rc;
    return cmd;
}

} // namespace pm::cli
