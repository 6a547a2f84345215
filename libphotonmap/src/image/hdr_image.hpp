#pragma once
// Decoding high-dynamic-range images (environment maps) from bytes.
#include <photonmap/frame.hpp>

#include <span>
#include <string>

namespace pm::detail {

// A Radiance RGBE (.hdr) or OpenEXR image, told apart by its first bytes;
// linear RGB floats, row 0 at the top. Throws ImageError naming `name`.
Image decode_hdr_image(std::span<const unsigned char> bytes, const std::string& name);

// OpenEXR from memory: the R, G, B channels (exr.cpp, the one OpenEXR user).
Image decode_exr(std::span<const unsigned char> bytes, const std::string& name);

} // namespace pm::detail
