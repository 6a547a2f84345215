#pragma once
// Recognition and header checks of the image formats glTF allows (PNG,
// JPEG and, with extensions, WebP and KTX2). Pixels are never decoded.
#include <span>
#include <string>

namespace pm::detail::gltf {

struct ImageCheck {
    std::string mime_type;     // "image/png", ...; empty when the format is not recognized
    bool truncated = false;    // the stream ends inside a header or chunk
    std::string problem;       // why the data is invalid; empty when it looks fine
};

ImageCheck check_image(std::span<const unsigned char> bytes);

} // namespace pm::detail::gltf
