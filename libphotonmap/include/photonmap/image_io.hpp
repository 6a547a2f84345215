#pragma once
#include <photonmap/frame.hpp>
#include <filesystem>
#include <string>
#include <vector>

namespace pm {

// Multi-layer linear OpenEXR: channels "<layer>.R/G/B" for every present layer
// (combined also as plain R, G, B so that any viewer shows it).
void write_exr(const Frame& frame, const std::filesystem::path& file);
std::vector<unsigned char> encode_exr(const Frame& frame);

// One layer, exposure-scaled and encoded to 8-bit sRGB.
void write_png(const Frame& frame, const std::filesystem::path& file,
               Layer layer = Layer::combined, float exposure = 1.0f);
std::vector<unsigned char> encode_png(const Image& image, float exposure = 1.0f);

// Reads the RGB (or "<layer>.RGB") channels of an EXR; throws ImageError.
Image read_exr(const std::filesystem::path& file, const std::string& layer = "");

} // namespace pm
