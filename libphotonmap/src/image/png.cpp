// The one user of stb_image_write.
#include <photonmap/error.hpp>
#include <photonmap/image_io.hpp>

#include "tonemap.hpp"

#include <stb_image_write.h>

#include <fstream>

namespace pm {

std::string to_string(ToneCurve t) {
    return t == ToneCurve::aces ? "aces" : "clip";
}

ToneCurve tone_curve_from_string(const std::string& s) {
    if (s == "clip") return ToneCurve::clip;
    if (s == "aces" || s == "filmic") return ToneCurve::aces;
    throw SettingsError("tone curve '" + s + "' is not one of clip, aces (filmic)");
}

std::vector<unsigned char> encode_png(const Image& image, const PngOptions& options) {
    if (image.width <= 0 || image.height <= 0) throw ImageError("cannot encode an empty image as PNG");
    std::vector<unsigned char> pixels(image.rgb.size());
    for (std::size_t i = 0; i + 2 < pixels.size(); i += 3) detail::to_srgb8(&image.rgb[i], options, &pixels[i]);
    std::vector<unsigned char> out;
    auto sink = [](void* ctx, void* data, int size) {
        auto* v = static_cast<std::vector<unsigned char>*>(ctx);
        v->insert(v->end(), static_cast<unsigned char*>(data), static_cast<unsigned char*>(data) + size);
    };
    if (!stbi_write_png_to_func(sink, &out, image.width, image.height, 3, pixels.data(), image.width * 3))
        throw ImageError("PNG encoding failed");
    return out;
}

std::vector<unsigned char> encode_png(const Image& image, float exposure) {
    return encode_png(image, PngOptions{.exposure = exposure});
}

void write_png(const Frame& frame, const std::filesystem::path& file, Layer layer, const PngOptions& options) {
    const std::vector<unsigned char> bytes = encode_png(frame.layer(layer), options);
    std::ofstream out(file, std::ios::binary);
    if (!out) throw ImageError(file.string() + ": cannot open for writing");
    out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    if (!out) throw ImageError(file.string() + ": write failed");
}

void write_png(const Frame& frame, const std::filesystem::path& file, Layer layer, float exposure) {
    write_png(frame, file, layer, PngOptions{.exposure = exposure});
}

} // namespace pm
