// The one user of OpenEXR: multi-layer files, one channel set per layer, and
// a header that says how the frame was made.
#include <photonmap/error.hpp>
#include <photonmap/image_io.hpp>
#include <photonmap/settings_io.hpp>
#include <photonmap/version.hpp>

#include "hdr_image.hpp"

#include <ImfArray.h>
#include <ImfChannelList.h>
#include <ImfDoubleAttribute.h>
#include <ImfFloatAttribute.h>
#include <ImfIntAttribute.h>
#include <ImfStandardAttributes.h>
#include <ImfStringAttribute.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfIO.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfStdIO.h>
#include <half.h>

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <system_error>
#include <cstring>
#include <deque>
#include <fstream>
#include <sstream>

namespace pm {

namespace {

// An in-memory output stream so the service can send EXR without temp files.
class MemoryOStream : public Imf::OStream {
public:
    MemoryOStream() : Imf::OStream("memory") {}
    void write(const char c[], int n) override {
        if (m_pos + std::size_t(n) > m_data.size()) m_data.resize(m_pos + std::size_t(n));
        std::memcpy(m_data.data() + m_pos, c, std::size_t(n));
        m_pos += std::size_t(n);
    }
    uint64_t tellp() override { return m_pos; }
    void seekp(uint64_t pos) override { m_pos = std::size_t(pos); }
    std::vector<unsigned char>& data() { return m_data; }

private:
    std::vector<unsigned char> m_data;
    std::size_t m_pos = 0;
};

// OpenEXR camera space (as RenderMan's): left-handed, +x right, +y up, +z the
// viewing direction; Imath matrices act on row vectors (p' = p M).
Imath::M44f world_to_camera(const Camera& c) {
    const glm::vec3 right = glm::normalize(glm::cross(c.forward, c.up));
    const glm::vec3 axes[3] = {right, c.up, c.forward};
    Imath::M44f m; // identity
    for (int col = 0; col < 3; ++col) {
        for (int row = 0; row < 3; ++row) m[row][col] = axes[col][row];
        m[3][col] = -glm::dot(axes[col], c.eye);
    }
    return m;
}

// NDC: (0, 0) the top-left and (1, 1) the bottom-right corner of the display
// window, after the homogeneous divide (perspective: w = camera z; orthographic: w = 1).
Imath::M44f world_to_ndc(const Camera& c, int width, int height) {
    const float aspect = float(width) / float(height);
    if (c.ymag > 0.0f) {
        const float sy = 0.5f / c.ymag, sx = sy / aspect;
        const Imath::M44f o(sx, 0.0f, 0.0f, 0.0f, //
                            0.0f, -sy, 0.0f, 0.0f, //
                            0.0f, 0.0f, 1.0f, 0.0f, //
                            0.5f, 0.5f, 0.0f, 1.0f);
        return world_to_camera(c) * o;
    }
    const float t = std::tan(0.5f * c.yfov);
    const Imath::M44f p(0.5f / (t * aspect), 0.0f, 0.0f, 0.0f, //
                        0.0f, -0.5f / t, 0.0f, 0.0f,           //
                        0.5f, 0.5f, 1.0f, 1.0f,                //
                        0.0f, 0.0f, 0.0f, 0.0f);
    return world_to_camera(c) * p;
}

// Each field of a settings JSON object as its own attribute "<prefix>.<field>".
void add_settings(Imf::Header& header, const std::string& prefix, const std::string& json) {
    const nlohmann::json fields = nlohmann::json::parse(json); // items() must not outlive it
    for (const auto& [key, value] : fields.items()) {
        const std::string name = prefix + "." + key;
        if (value.is_number_integer() && value.get<long long>() >= INT32_MIN && value.get<long long>() <= INT32_MAX)
            header.insert(name, Imf::IntAttribute(value.get<int>()));
        else if (value.is_number())
            header.insert(name, Imf::DoubleAttribute(value.get<double>()));
        else
            header.insert(name, Imf::StringAttribute(value.is_string() ? value.get<std::string>() : value.dump()));
    }
}

void add_metadata(Imf::Header& header, const Frame& frame, const ExrMetadata& meta) {
    header.insert("software", Imf::StringAttribute(std::string("photonmap ") + kVersion));
    Imf::addChromaticities(header, Imf::Chromaticities()); // the default: Rec.709 primaries, D65 white
    Imf::addWorldToCamera(header, world_to_camera(frame.camera));
    // NDC of the whole frame (a region frame is a window of it).
    Imf::addWorldToNDC(header, world_to_ndc(frame.camera, frame.settings.width, frame.settings.height));
    if (frame.camera.ymag > 0.0f) header.insert("photonmap.camera.ymag", Imf::FloatAttribute(frame.camera.ymag));
    else header.insert("photonmap.camera.yfov", Imf::FloatAttribute(frame.camera.yfov));
    if (!frame.camera.name.empty()) header.insert("photonmap.camera.name", Imf::StringAttribute(frame.camera.name));
    if (!meta.scene_id.empty()) header.insert("photonmap.scene_id", Imf::StringAttribute(meta.scene_id));
    add_settings(header, "photonmap.render", to_json(frame.settings));
    if (meta.photons) add_settings(header, "photonmap.photons", to_json(*meta.photons));
    header.insert("photonmap.seed", Imf::StringAttribute(std::to_string(frame.settings.seed))); // u64, exact
    // The frame's estimate of its own RMSE against the converged image (Frame::error).
    header.insert("photonmap.error.rmse", Imf::DoubleAttribute(frame.error.rmse));
    header.insert("photonmap.error.noise", Imf::DoubleAttribute(frame.error.noise));
    header.insert("photonmap.error.photon_map", Imf::DoubleAttribute(frame.error.photon_map));
    header.insert("photonmap.stopped_by", Imf::StringAttribute(to_string(frame.stopped_by)));
    header.insert("photonmap.passes", Imf::IntAttribute(frame.passes));
    for (const PhaseTimings* timings : {&meta.timings, &frame.timings})
        for (const auto& [phase, seconds] : *timings)
            header.insert("photonmap.time." + phase, Imf::DoubleAttribute(seconds));
}

// Channels of one interleaved float buffer, stored as FLOAT or HALF. A half
// file needs half pixels in memory: the copies live in `halves`.
class Channels {
public:
    Channels(Imf::Header& header, bool half) : m_header(header), m_half(half) {}

    // full: 32-bit even in a half file.
    void add(const std::string& name, const float* base, std::size_t stride, std::size_t count, int width,
             bool full = false) {
        const std::size_t ys = stride * std::size_t(width);
        if (!m_half || full) {
            m_header.channels().insert(name, Imf::Channel(Imf::FLOAT));
            m_fb.insert(name, Imf::Slice(Imf::FLOAT, (char*)base, stride * sizeof(float), ys * sizeof(float)));
            return;
        }
        std::vector<::half>& h = m_halves.emplace_back(count);
        for (std::size_t i = 0; i < count; ++i) h[i] = ::half(base[i * stride]);
        m_header.channels().insert(name, Imf::Channel(Imf::HALF));
        m_fb.insert(name, Imf::Slice(Imf::HALF, (char*)h.data(), sizeof(::half), sizeof(::half) * std::size_t(width)));
    }

    void add_rgb(const std::string& prefix, const Image& img, const char* const names[3]) {
        for (int c = 0; c < 3; ++c)
            add(prefix.empty() ? names[c] : prefix + "." + names[c], img.rgb.data() + c, 3,
                std::size_t(img.width) * std::size_t(img.height), img.width);
    }

    const Imf::FrameBuffer& frame_buffer() const { return m_fb; }

private:
    Imf::Header& m_header;
    bool m_half;
    Imf::FrameBuffer m_fb;
    std::deque<std::vector<::half>> m_halves; // stable addresses
};

void write_frame(const Frame& frame, const ExrOptions& options, Imf::OStream& stream) {
    Imf::Header header(frame.width, frame.height);
    add_metadata(header, frame, options.metadata);
    Channels ch(header, options.half);
    static const char* const rgb[] = {"R", "G", "B"};
    static const char* const xyz[] = {"X", "Y", "Z"};
    for (Layer l : kAllLayers)
        if (frame.has(l)) ch.add_rgb(to_string(l), frame.layer(l), rgb);
    ch.add_rgb("", frame.layer(Layer::combined), rgb); // plain RGB: what viewers show by default
    if (frame.aux) {
        ch.add_rgb("albedo", frame.aux->albedo, rgb);
        ch.add_rgb("normal", frame.aux->normal, xyz);
        // Depth stays 32-bit: half floats step by 2 units past 2048.
        ch.add("Z", frame.aux->depth.data(), 1, frame.aux->depth.size(), frame.width, true);
    }
    Imf::OutputFile file(stream, header);
    file.setFrameBuffer(ch.frame_buffer());
    file.writePixels(frame.height);
}

// Reads an EXR's image bytes from memory (an environment image inside a GLB).
class MemoryIStream : public Imf::IStream {
public:
    explicit MemoryIStream(std::span<const unsigned char> bytes) : Imf::IStream("memory"), m_bytes(bytes) {}
    bool read(char c[], int n) override {
        if (n < 0 || m_pos + std::size_t(n) > m_bytes.size()) throw ImageError("EXR data ends early");
        std::memcpy(c, m_bytes.data() + m_pos, std::size_t(n));
        m_pos += std::size_t(n);
        return m_pos < m_bytes.size();
    }
    uint64_t tellg() override { return m_pos; }
    void seekg(uint64_t pos) override { m_pos = std::size_t(std::min<uint64_t>(pos, m_bytes.size())); }

private:
    std::span<const unsigned char> m_bytes;
    std::size_t m_pos = 0;
};

// How far each EXR compression can expand its data, at most (generous
// bounds: zlib's is 1032:1; RLE stores a run of up to 128 bytes in 2).
double max_expansion(Imf::Compression c) {
    switch (c) {
    case Imf::NO_COMPRESSION: return 1.0;
    case Imf::RLE_COMPRESSION: return 64.0;
    case Imf::ZIPS_COMPRESSION:
    case Imf::ZIP_COMPRESSION: return 1040.0;
    case Imf::PXR24_COMPRESSION: return 1400.0;
    case Imf::B44_COMPRESSION:
    case Imf::B44A_COMPRESSION: return 32.0;
    default: return 8192.0; // PIZ, DWAA, DWAB and later ones
    }
}

// The RGB (or "<layer>.RGB") channels of an open EXR as floats. `available`:
// the file's size in bytes; the data window the header declares must fit in
// what that many bytes can expand to, and in `max_bytes` (0: no budget),
// before the image is allocated.
Image read_rgb(Imf::InputFile& file, const std::string& layer, const std::string& name, std::uint64_t available,
               std::size_t max_bytes) {
    const Imath::Box2i dw = file.header().dataWindow();
    const long long lw = (long long)dw.max.x - dw.min.x + 1, lh = (long long)dw.max.y - dw.min.y + 1;
    if (lw <= 0 || lh <= 0 || lw * lh > (1LL << 28)) throw ImageError(name + ": unsupported EXR size");
    double pixel_bytes = 0.0;
    for (auto c = file.header().channels().begin(); c != file.header().channels().end(); ++c)
        pixel_bytes += c.channel().type == Imf::HALF ? 2.0 : 4.0;
    const double raw = double(lw) * double(lh) * pixel_bytes;
    if (raw > double(available) * max_expansion(file.header().compression()) + double(1 << 20))
        throw ImageError(name + ": the header declares " + std::to_string(lw) + "x" + std::to_string(lh) +
                         " pixels, more than its " + std::to_string(available) + " bytes can hold");
    detail::check_image_budget(lw, lh, max_bytes, name);
    const int w = int(lw), h = int(lh);
    Image img(w, h);
    Imf::FrameBuffer fb;
    const std::size_t xs = 3 * sizeof(float), ys = xs * std::size_t(w);
    const char* names[] = {"R", "G", "B"};
    for (int c = 0; c < 3; ++c) {
        const std::string channel = layer.empty() ? names[c] : layer + "." + names[c];
        if (!file.header().channels().findChannel(channel)) throw ImageError(name + ": no channel " + channel);
        char* base = (char*)(img.rgb.data() + c) - std::ptrdiff_t(dw.min.x) * std::ptrdiff_t(xs) -
                     std::ptrdiff_t(dw.min.y) * std::ptrdiff_t(ys);
        fb.insert(channel, Imf::Slice(Imf::FLOAT, base, xs, ys));
    }
    file.setFrameBuffer(fb);
    file.readPixels(dw.min.y, dw.max.y);
    return img;
}

} // namespace

std::vector<unsigned char> encode_exr(const Frame& frame, const ExrOptions& options) {
    try {
        MemoryOStream stream;
        write_frame(frame, options, stream);
        return std::move(stream.data());
    } catch (const std::exception& e) {
        throw ImageError(std::string("EXR encoding failed: ") + e.what());
    }
}

void write_exr(const Frame& frame, const std::filesystem::path& path, const ExrOptions& options) {
    try {
        std::ofstream out(path, std::ios::binary);
        if (!out) throw ImageError(path.string() + ": cannot open for writing");
        Imf::StdOFStream stream(out, path.string().c_str());
        write_frame(frame, options, stream);
    } catch (const ImageError&) {
        throw;
    } catch (const std::exception& e) {
        throw ImageError(path.string() + ": " + e.what());
    }
}

Image read_exr(const std::filesystem::path& path, const std::string& layer) {
    try {
        Imf::InputFile file(path.string().c_str());
        std::error_code ec;
        const std::uintmax_t size = std::filesystem::file_size(path, ec);
        return read_rgb(file, layer, path.string(), ec ? std::uint64_t(-1) : std::uint64_t(size), 0);
    } catch (const ImageError&) {
        throw;
    } catch (const std::exception& e) {
        throw ImageError(path.string() + ": " + e.what());
    }
}

namespace detail {

Image decode_exr(std::span<const unsigned char> bytes, const std::string& name, std::size_t max_bytes) {
    try {
        MemoryIStream stream(bytes);
        Imf::InputFile file(stream);
        return read_rgb(file, "", name, bytes.size(), max_bytes);
    } catch (const Error&) { // ImageError, TextureBudgetError
        throw;
    } catch (const std::exception& e) {
        throw ImageError(name + ": " + e.what());
    }
}

} // namespace detail

} // namespace pm
