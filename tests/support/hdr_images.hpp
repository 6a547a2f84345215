#pragma once
// Small HDR images for tests: equirectangular maps built in memory and
// encoded as Radiance RGBE (.hdr, flat scanlines) or OpenEXR bytes.
#include <photonmap/frame.hpp>
#include <photonmap/image_io.hpp>

#include <cmath>
#include <string>
#include <vector>

namespace pm::test {

// Uncompressed Radiance RGBE, which stb_image reads like any .hdr.
inline std::vector<unsigned char> encode_rgbe(const Image& img) {
    const std::string header = "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y " + std::to_string(img.height) + " +X " +
                               std::to_string(img.width) + "\n";
    std::vector<unsigned char> out(header.begin(), header.end());
    for (std::size_t i = 0; i < img.rgb.size(); i += 3) {
        const float r = img.rgb[i], g = img.rgb[i + 1], b = img.rgb[i + 2];
        const float m = std::max(r, std::max(g, b));
        if (m < 1e-32f) {
            out.insert(out.end(), {0, 0, 0, 0});
            continue;
        }
        int e = 0;
        const float f = std::frexp(m, &e) * 256.0f / m;
        out.insert(out.end(), {(unsigned char)(r * f), (unsigned char)(g * f), (unsigned char)(b * f),
                               (unsigned char)(e + 128)});
    }
    return out;
}

inline std::vector<unsigned char> encode_exr_image(const Image& img) {
    Frame f;
    f.width = img.width;
    f.height = img.height;
    f.layers[std::size_t(Layer::combined)] = img;
    return encode_exr(f);
}

// Black but for a patch of pixels [x0, x1) x [y0, y1) of radiance `value`
// (powers of two survive RGBE exactly).
inline Image patch_image(int w, int h, int x0, int x1, int y0, int y1, float value) {
    Image img(w, h);
    for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x)
            for (int c = 0; c < 3; ++c) img.rgb[(std::size_t(y) * w + x) * 3 + c] = value;
    return img;
}

} // namespace pm::test
