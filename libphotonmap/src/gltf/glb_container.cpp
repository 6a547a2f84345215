#include "glb_container.hpp"

#include <cstdio>
#include <cstring>

namespace pm::detail::gltf {

namespace {

constexpr std::uint32_t kMagic = 0x46546C67;     // "glTF"
constexpr std::uint32_t kJsonChunk = 0x4E4F534A; // "JSON"
constexpr std::uint32_t kBinChunk = 0x004E4942;  // "BIN\0"

std::uint32_t read_u32(std::span<const unsigned char> b, std::size_t at) {
    return std::uint32_t(b[at]) | std::uint32_t(b[at + 1]) << 8 | std::uint32_t(b[at + 2]) << 16 |
           std::uint32_t(b[at + 3]) << 24;
}

std::string where(std::size_t offset) { return "GLB byte " + std::to_string(offset); }

std::string chunk_name(std::uint32_t type) {
    if (type == kJsonChunk) return "JSON";
    if (type == kBinChunk) return "BIN";
    char buf[16];
    std::snprintf(buf, sizeof buf, "0x%08x", unsigned(type));
    return buf;
}

} // namespace

bool looks_like_glb(std::span<const unsigned char> bytes) {
    return bytes.size() >= 4 && read_u32(bytes, 0) == kMagic;
}

GlbChunks read_glb(std::span<const unsigned char> bytes, Report& report) {
    GlbChunks out;
    const std::size_t size = bytes.size();
    if (size < 12) {
        report.error(where(size), "unexpected end of GLB header (" + std::to_string(size) + " of 12 bytes)");
        return out;
    }
    if (read_u32(bytes, 0) != kMagic) {
        report.error(where(0), "invalid GLB magic " + chunk_name(read_u32(bytes, 0)) + " (expected \"glTF\")");
        return out;
    }
    if (const std::uint32_t version = read_u32(bytes, 4); version != 2) {
        report.error(where(4), "unsupported GLB version " + std::to_string(version) + " (expected 2)");
        return out;
    }
    const std::size_t declared = read_u32(bytes, 8);
    if (declared < 20)
        report.error(where(8), "declared GLB length " + std::to_string(declared) + " is too small for a JSON chunk");

    // Chunks up to the declared length (or the end of the data, if that comes first).
    std::size_t offset = 12;
    std::size_t index = 0;
    bool truncated = false;
    bool seen_json = false, seen_bin = false;
    while (offset < declared && offset < size) {
        if (size - offset < 8) {
            report.error(where(offset), "unexpected end of chunk header");
            truncated = true;
            break;
        }
        const std::size_t length = read_u32(bytes, offset);
        const std::uint32_t type = read_u32(bytes, offset + 4);
        const std::size_t header_at = offset;
        offset += 8;
        if (length % 4 != 0)
            report.error(where(header_at), "length of " + chunk_name(type) + " chunk (" + std::to_string(length) +
                                               ") is not a multiple of 4");
        if (offset + length > declared)
            report.error(where(header_at), chunk_name(type) + " chunk length (" + std::to_string(length) +
                                               ") does not fit the declared GLB length");
        if (length > size - offset) {
            report.error(where(size), "unexpected end of " + chunk_name(type) + " chunk data");
            truncated = true;
            break;
        }
        const std::span<const unsigned char> data = bytes.subspan(offset, length);

        if (index == 0 && type != kJsonChunk)
            report.error(where(header_at), "first chunk must be JSON, found " + chunk_name(type));
        if (type == kJsonChunk) {
            if (length == 0) report.error(where(header_at), "JSON chunk must not be empty");
            if (seen_json) {
                report.error(where(header_at), "second JSON chunk");
            } else {
                seen_json = true;
                if (index == 0) {
                    out.has_json = true;
                    out.json = data;
                }
            }
        } else if (type == kBinChunk) {
            if (seen_bin) {
                report.error(where(header_at), "second BIN chunk");
            } else {
                seen_bin = true;
                if (index != 1 && seen_json) {
                    report.error(where(header_at), "BIN chunk must be the second chunk");
                } else if (index == 1) {
                    out.has_bin = true;
                    out.bin = data;
                }
            }
        } else {
            report.warning(where(header_at), "unknown GLB chunk type " + chunk_name(type) + " ignored");
        }
        offset += length;
        ++index;
    }
    if (!truncated) {
        if (offset != declared)
            report.error(where(offset), "declared GLB length " + std::to_string(declared) +
                                            " does not match the chunks' end at " + std::to_string(offset));
        else if (size > offset)
            report.warning(where(offset), std::to_string(size - offset) + " extra byte(s) after the GLB data");
    }
    if (!out.has_json && report.errors().empty()) report.error(where(12), "GLB has no JSON chunk");
    return out;
}

} // namespace pm::detail::gltf
