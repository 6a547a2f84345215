#include "gltf_image_check.hpp"

#include <cstdint>
#include <cstring>

namespace pm::detail::gltf {

namespace {

std::uint32_t be32(std::span<const unsigned char> b, std::size_t at) {
    return std::uint32_t(b[at]) << 24 | std::uint32_t(b[at + 1]) << 16 | std::uint32_t(b[at + 2]) << 8 |
           std::uint32_t(b[at + 3]);
}

bool starts_with(std::span<const unsigned char> b, const char* sig, std::size_t n, std::size_t at = 0) {
    return b.size() >= at + n && std::memcmp(b.data() + at, sig, n) == 0;
}

// The most deflate can expand: a stream of repeated bytes costs at least two
// bits per 258-byte match (1032:1), plus block and zlib headers.
constexpr std::uint64_t kMaxDeflateRatio = 1032;
constexpr std::uint64_t kDeflateSlack = 1024;

int png_channels(int colour_type) {
    switch (colour_type) {
    case 0: return 1;
    case 2: return 3;
    case 3: return 1;
    case 4: return 2;
    default: return 4;
    }
}

// Signature, IHDR first with sane fields, chunks up to IEND; and image data
// (IDAT) that can hold the rows the header declares: a header claiming 8192
// rows over a few hundred bytes of data is refused here, before a decoder
// allocates for the declared size.
void check_png(std::span<const unsigned char> b, ImageCheck& out) {
    std::size_t at = 8;
    bool first = true;
    std::uint64_t declared_w = 0, declared_h = 0, row_bytes = 0, idat = 0;
    while (true) {
        if (b.size() - at < 12) {
            out.truncated = true;
            return;
        }
        const std::uint32_t length = be32(b, at);
        const std::span<const unsigned char> type = b.subspan(at + 4, 4);
        if (length > 0x7FFFFFFFu) {
            out.problem = "PNG chunk length out of range";
            return;
        }
        if (b.size() - at - 12 < length) {
            out.truncated = true;
            return;
        }
        if (first) {
            if (std::memcmp(type.data(), "IHDR", 4) != 0 || length != 13) {
                out.problem = "PNG does not start with an IHDR chunk";
                return;
            }
            const std::span<const unsigned char> h = b.subspan(at + 8, 13);
            const std::uint32_t width = be32(h, 0), height = be32(h, 4);
            const int depth = h[8], color = h[9];
            const bool depth_ok = (color == 0 && (depth == 1 || depth == 2 || depth == 4 || depth == 8 || depth == 16)) ||
                                  (color == 3 && (depth == 1 || depth == 2 || depth == 4 || depth == 8)) ||
                                  ((color == 2 || color == 4 || color == 6) && (depth == 8 || depth == 16));
            if (width == 0 || height == 0 || width > 0x7FFFFFFFu || height > 0x7FFFFFFFu) {
                out.problem = "PNG has invalid dimensions";
                return;
            }
            if (!depth_ok || h[10] != 0 || h[11] != 0 || h[12] > 1) {
                out.problem = "PNG header has invalid bit depth, colour type, compression, filter or interlace";
                return;
            }
            first = false;
            declared_w = width;
            declared_h = height;
            row_bytes = 1 + (declared_w * std::uint64_t(png_channels(color)) * std::uint64_t(depth) + 7) / 8;
        }
        if (std::memcmp(type.data(), "IDAT", 4) == 0) idat += length;
        if (std::memcmp(type.data(), "IEND", 4) == 0) {
            // Interlaced rows are no fewer bytes in all than plain ones (less
            // one filter byte per pass row, which the slack covers).
            const std::uint64_t raw = declared_h * row_bytes;
            if (raw > idat * kMaxDeflateRatio + kDeflateSlack)
                out.problem = "PNG declares " + std::to_string(declared_w) + "x" + std::to_string(declared_h) + " pixels (" +
                              std::to_string(raw) + " bytes of rows) but holds " + std::to_string(idat) +
                              " bytes of image data, which cannot expand to that many";
            return;
        }
        at += 12 + length;
    }
}

// Marker segments from SOI up to the start of scan data.
void check_jpeg(std::span<const unsigned char> b, ImageCheck& out) {
    std::size_t at = 2;
    bool frame = false;
    while (true) {
        if (at >= b.size()) {
            out.truncated = true;
            return;
        }
        if (b[at] != 0xFF) {
            out.problem = "invalid JPEG marker";
            return;
        }
        while (at < b.size() && b[at] == 0xFF) ++at; // fill bytes
        if (at >= b.size()) {
            out.truncated = true;
            return;
        }
        const int marker = b[at++];
        if (marker == 0xD8 || marker == 0x00) {
            out.problem = "invalid JPEG marker";
            return;
        }
        if (marker == 0x01 || (marker >= 0xD0 && marker <= 0xD7)) continue; // stand-alone markers
        if (marker == 0xD9) {
            if (!frame) out.problem = "JPEG ends before a frame header";
            return;
        }
        if (b.size() - at < 2) {
            out.truncated = true;
            return;
        }
        const std::size_t length = std::size_t(b[at]) << 8 | b[at + 1];
        if (length < 2) {
            out.problem = "invalid JPEG marker segment length";
            return;
        }
        if (b.size() - at < length) {
            out.truncated = true;
            return;
        }
        const bool sof = marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
        if (sof) {
            if (length < 8) {
                out.problem = "invalid JPEG frame header";
                return;
            }
            const int width = b[at + 5] << 8 | b[at + 6];
            if (width == 0) {
                out.problem = "JPEG frame has zero width";
                return;
            }
            frame = true;
        }
        if (marker == 0xDA) { // start of scan: entropy-coded data follows
            if (!frame) out.problem = "JPEG scan before a frame header";
            return;
        }
        at += length;
    }
}

} // namespace

ImageCheck check_image(std::span<const unsigned char> bytes) {
    ImageCheck out;
    if (starts_with(bytes, "\x89PNG\r\n\x1a\n", 8)) {
        out.mime_type = "image/png";
        check_png(bytes, out);
    } else if (bytes.size() >= 3 && bytes[0] == 0xFF && bytes[1] == 0xD8 && bytes[2] == 0xFF) {
        out.mime_type = "image/jpeg";
        check_jpeg(bytes, out);
    } else if (starts_with(bytes, "RIFF", 4) && starts_with(bytes, "WEBP", 4, 8)) {
        out.mime_type = "image/webp";
        if (bytes.size() < 20) out.truncated = true;
    } else if (starts_with(bytes, "\xABKTX 20\xBB\r\n\x1A\n", 12)) {
        out.mime_type = "image/ktx2";
        if (bytes.size() < 80) out.truncated = true;
    }
    return out;
}

} // namespace pm::detail::gltf
