#pragma once
#include <photonmap/frame.hpp>
#include <photonmap/settings.hpp>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace pm {

// How linear radiance becomes a display value, after exposure.
enum class ToneCurve {
    clip, // clamp to [0, 1]: exact below 1, highlights burn out
    aces, // Hill's fit of the ACES RRT+ODT (filmic): highlights roll off, mid-tones gain contrast
};
std::string to_string(ToneCurve t);
ToneCurve tone_curve_from_string(const std::string& s); // throws SettingsError

struct PngOptions {
    float exposure = 1.0f;          // linear multiplier before the tone curve
    ToneCurve tone = ToneCurve::clip;
};

// What the EXR header says about the frame beyond its pixels. Every field is optional.
// (The frame itself contributes the camera, the render settings with their
// seed and the render's phase timings.)
struct ExrMetadata {
    std::string scene_id;                  // e.g. the service's content hash
    std::optional<PhotonSettings> photons; // the maps' settings, each written as an attribute
    PhaseTimings timings;                  // more phases (scene load, photon map build)
};

struct ExrOptions {
    bool half = false;              // 16-bit half floats instead of 32-bit floats
    ExrMetadata metadata;
};

// Multi-layer linear OpenEXR: channels "<layer>.R/G/B" for every present layer
// (combined also as plain R, G, B so that any viewer shows it); the auxiliary
// layers as albedo.R/G/B, normal.X/Y/Z and Z (depth). The header carries
// software, chromaticities (Rec.709), the camera matrices (worldToCamera,
// worldToNDC), phase timings and options.metadata.
void write_exr(const Frame& frame, const std::filesystem::path& file, const ExrOptions& options = {});
std::vector<unsigned char> encode_exr(const Frame& frame, const ExrOptions& options = {});

// One layer, exposure-scaled, tone-mapped and encoded to 8-bit sRGB.
void write_png(const Frame& frame, const std::filesystem::path& file,
               Layer layer = Layer::combined, float exposure = 1.0f);
void write_png(const Frame& frame, const std::filesystem::path& file, Layer layer, const PngOptions& options);
std::vector<unsigned char> encode_png(const Image& image, float exposure = 1.0f);
std::vector<unsigned char> encode_png(const Image& image, const PngOptions& options);

// Reads the RGB (or "<layer>.RGB") channels of an EXR; throws ImageError.
Image read_exr(const std::filesystem::path& file, const std::string& layer = "");

} // namespace pm
