// The one user of stb_image's float (Radiance RGBE) decoder.
#include "hdr_image.hpp"

#include <photonmap/error.hpp>

#include <stb_image.h>

#include <cstring>
#include <memory>

namespace pm::detail {

namespace {

bool starts_with(std::span<const unsigned char> b, const char* magic) {
    const std::size_t n = std::strlen(magic);
    return b.size() >= n && std::memcmp(b.data(), magic, n) == 0;
}

Image decode_rgbe(std::span<const unsigned char> bytes, const std::string& name) {
    if (bytes.size() > std::size_t(INT32_MAX)) throw ImageError(name + ": image too large");
    int w = 0, h = 0, channels = 0;
    // stbi_loadf on an 8-bit image would apply its own gamma guess; only accept true HDR.
    if (!stbi_is_hdr_from_memory(bytes.data(), int(bytes.size())))
        throw ImageError(name + ": not a Radiance RGBE image");
    std::unique_ptr<float, void (*)(void*)> data(
        stbi_loadf_from_memory(bytes.data(), int(bytes.size()), &w, &h, &channels, 3), stbi_image_free);
    if (!data) throw ImageError(name + ": cannot decode Radiance RGBE image (" + stbi_failure_reason() + ")");
    if (w <= 0 || h <= 0) throw ImageError(name + ": empty image");
    Image img(w, h);
    std::memcpy(img.rgb.data(), data.get(), img.rgb.size() * sizeof(float));
    return img;
}

} // namespace

Image decode_hdr_image(std::span<const unsigned char> bytes, const std::string& name) {
    static const unsigned char kExrMagic[4] = {0x76, 0x2f, 0x31, 0x01};
    if (bytes.size() >= 4 && std::memcmp(bytes.data(), kExrMagic, 4) == 0) return decode_exr(bytes, name);
    if (starts_with(bytes, "#?RADIANCE") || starts_with(bytes, "#?RGBE")) return decode_rgbe(bytes, name);
    throw ImageError(name + ": not a Radiance .hdr or OpenEXR image (the environment needs linear HDR data)");
}

} // namespace pm::detail
