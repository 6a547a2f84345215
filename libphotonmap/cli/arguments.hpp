#pragma once
// Command-line parsing for `photonmap`: flags map onto the library's settings.
#include <photonmap/image_io.hpp>
#include <photonmap/scene.hpp>
#include <photonmap/settings.hpp>

#include <glm/vec3.hpp>
#include <optional>
#include <string>

namespace pm::cli {

// --eye/--target/--up/--yfov: a camera given on the command line.
struct CameraOverride {
    std::optional<glm::vec3> eye, target, up;
    std::optional<float> yfov; // radians, like glTF and the service
};

struct RenderCommand {
    std::string scene;
    std::string out_exr;      // empty: <scene stem>.exr
    std::string out_png;      // empty: the EXR's name with .png
    bool write_png = true;
    std::string png_layer = "combined";
    PngOptions png;           // exposure, tone curve
    ExrOptions exr;           // half floats
    bool aux = false;         // albedo, normal, depth layers
    std::string reference;    // EXR to compare with (prints RMSE)
    std::string regions;      // regions.json for per-region means
    std::string path;         // camera path JSON: render every frame of it with one set of maps
    std::size_t camera = 0;
    CameraOverride look;
    LoadOptions load;         // --environment, --no-default-light (scene_flags.hpp)
    PhotonSettings photons;
    RenderSettings render;
    ThreadSettings threads;
    bool quiet = false;
    bool estimate_only = false; // --estimate: print the cost model's prediction and exit
    double target_error = 0.0;  // --target-error (RenderOptions)
    double time_budget = 0.0;   // --time-budget (RenderOptions, or the passes' budget)
    bool progressive = false;   // --quality converge: render_progressive
    int passes = 0;             // --passes (ProgressiveOptions::max_passes)
};

struct InfoCommand {
    std::string scene;
    LoadOptions load;
};

struct Command {
    std::optional<RenderCommand> render;
    std::optional<InfoCommand> info;
    std::string help;         // non-empty: print this and exit 0
    bool version = false;
};

// Throws pm::SettingsError naming the offending flag.
Command parse_arguments(int argc, char** argv);
std::string usage();                       // the commands
std::string command_help(const std::string& command); // every flag of one command

} // namespace pm::cli
