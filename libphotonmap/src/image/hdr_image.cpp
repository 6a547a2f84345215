// The one user of stb_image's float (Radiance RGBE) decoder.
#include "hdr_image.hpp"

#include <photonmap/error.hpp>

#include <stb_image.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>

namespace pm::detail {

namespace {

bool starts_with(std::span<const unsigned char> b, const char* magic) {
    const std::size_t n = std::strlen(magic);
    return b.size() >= n && std::memcmp(b.data(), magic, n) == 0;
}

// The fewest bytes stb_image's RGBE reader accepts for h scanlines of w
// pixels: a run-length scanline (widths 8 to 32767) is a 4-byte header and,
// for each of the 4 channels, runs of at most 127 values in 2 bytes; any
// other scanline is 4 bytes a pixel.
std::uint64_t min_rgbe_bytes(std::uint64_t w, std::uint64_t h) {
    if (w >= 8 && w < 32768) return h * (4 + 4 * 2 * ((w + 126) / 127));
    return h * w * 4;
}

Image decode_rgbe(std::span<const unsigned char> bytes, const std::string& name, std::size_t max_bytes) {
    if (bytes.size() > std::size_t(INT32_MAX)) throw ImageError(name + ": image too large");
    int w = 0, h = 0, channels = 0;
    // stbi_loadf on an 8-bit image would apply its own gamma guess; only accept true HDR.
    if (!stbi_is_hdr_from_memory(bytes.data(), int(bytes.size())))
        throw ImageError(name + ": not a Radiance RGBE image");
    if (!stbi_info_from_memory(bytes.data(), int(bytes.size()), &w, &h, &channels) || w <= 0 || h <= 0)
        throw ImageError(name + ": cannot read the Radiance RGBE header (" +
                         (stbi_failure_reason() ? stbi_failure_reason() : "unknown") + ")");
    const std::string size = std::to_string(w) + "x" + std::to_string(h);
    if (min_rgbe_bytes(std::uint64_t(w), std::uint64_t(h)) > bytes.size())
        throw ImageError(name + ": the header declares " + size + " pixels, more than its " +
                         std::to_string(bytes.size()) + " bytes can hold");
    check_image_budget(w, h, max_bytes, name);
    std::unique_ptr<float, void (*)(void*)> data(
        stbi_loadf_from_memory(bytes.data(), int(bytes.size()), &w, &h, &channels, 3), stbi_image_free);
    if (!data) throw ImageError(name + ": cannot decode Radiance RGBE image (" + stbi_failure_reason() + ")");
    if (w <= 0 || h <= 0) throw ImageError(name + ": empty image");
    Image img(w, h);
    std::memcpy(img.rgb.data(), data.get(), img.rgb.size() * sizeof(float));
    return img;
}

} // namespace

void check_image_budget(long long width, long long height, std::size_t max_bytes, const std::string& name) {
    if (max_bytes == 0) return;
    const double bytes = double(width) * double(height) * 3.0 * sizeof(float);
    if (bytes <= double(max_bytes)) return;
    auto mib = [](double b) { return std::to_string((long long)std::ceil(b / double(1 << 20))); };
    throw TextureBudgetError(name + ": " + std::to_string(width) + "x" + std::to_string(height) + " pixels decode to " +
                             mib(bytes) + " MiB, over the scene's texture budget of " + mib(double(max_bytes)) +
                             " MiB");
}

Image decode_hdr_image(std::span<const unsigned char> bytes, const std::string& name, std::size_t max_bytes) {
    static const unsigned char kExrMagic[4] = {0x76, 0x2f, 0x31, 0x01};
    if (bytes.size() >= 4 && std::memcmp(bytes.data(), kExrMagic, 4) == 0) return decode_exr(bytes, name, max_bytes);
    if (starts_with(bytes, "#?RADIANCE") || starts_with(bytes, "#?RGBE")) return decode_rgbe(bytes, name, max_bytes);
    throw ImageError(name + ": not a Radiance .hdr or OpenEXR image (the environment needs linear HDR data)");
}

} // namespace pm::detail
