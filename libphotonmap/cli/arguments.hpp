#pragma once
// Command-line parsing for `photonmap`: flags map onto the library's settings.
#include <photonmap/settings.hpp>

#include <optional>
#include <string>

namespace pm::cli {

struct RenderCommand {
    std::string scene;
    std::string out_exr;      // empty: <scene stem>.exr
    std::string out_png;      // empty: <scene stem>.png
    bool write_png = true;
    std::string png_layer = "combined";
    std::string reference;    // EXR to compare with (prints RMSE)
    std::string regions;      // regions.json for per-region means
    std::string path;         // camera path JSON: render every frame of it with one set of maps
    std::size_t camera = 0;
    PhotonSettings photons;
    RenderSettings render;
    ThreadSettings threads;
    bool quiet = false;
};

struct InfoCommand {
    std::string scene;
};

struct Command {
    std::optional<RenderCommand> render;
    std::optional<InfoCommand> info;
    bool help = false;
    bool version = false;
};

// Throws pm::SettingsError naming the offending flag.
Command parse_arguments(int argc, char** argv);
std::string usage();

} // namespace pm::cli
