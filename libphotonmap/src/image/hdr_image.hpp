#pragma once
// Decoding high-dynamic-range images (environment maps) from bytes.
#include <photonmap/frame.hpp>

#include <span>
#include <string>

namespace pm::detail {

// A Radiance RGBE (.hdr) or OpenEXR image, told apart by its first bytes;
// linear RGB floats, row 0 at the top. Throws ImageError naming `name`.
//
// Before any pixel is allocated, the size the header declares is checked
// against the data there is (an RLE scanline or a compressed EXR chunk can
// expand only so far: a header that claims more is refused) and, when
// `max_bytes` is not 0, the decoded image (12 bytes a pixel) against it
// (TextureBudgetError).
Image decode_hdr_image(std::span<const unsigned char> bytes, const std::string& name, std::size_t max_bytes = 0);

// OpenEXR from memory: the R, G, B channels (exr.cpp, the one OpenEXR user),
// with the checks above.
Image decode_exr(std::span<const unsigned char> bytes, const std::string& name, std::size_t max_bytes = 0);

// Throws TextureBudgetError when a width x height RGB float image is more
// than `max_bytes` (0: no limit).
void check_image_budget(long long width, long long height, std::size_t max_bytes, const std::string& name);

} // namespace pm::detail
