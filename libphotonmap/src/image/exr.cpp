// The one user of OpenEXR: multi-layer files, one channel set per layer.
#include <photonmap/error.hpp>
#include <photonmap/image_io.hpp>

#include <ImfArray.h>
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfIO.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfStdIO.h>

#include <cstring>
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

void write_frame(const Frame& frame, Imf::OStream& stream) {
    Imf::Header header(frame.width, frame.height);
    Imf::FrameBuffer fb;
    const std::size_t xs = 3 * sizeof(float), ys = xs * std::size_t(frame.width);
    auto add = [&](const std::string& prefix, const Image& img) {
        const char* names[] = {"R", "G", "B"};
        for (int c = 0; c < 3; ++c) {
            const std::string name = prefix.empty() ? names[c] : prefix + "." + names[c];
            header.channels().insert(name, Imf::Channel(Imf::FLOAT));
            fb.insert(name, Imf::Slice(Imf::FLOAT, (char*)(img.rgb.data() + c), xs, ys));
        }
    };
    for (Layer l : kAllLayers)
        if (frame.has(l)) add(to_string(l), frame.layer(l));
    add("", frame.layer(Layer::combined)); // plain RGB: what viewers show by default
    Imf::OutputFile file(stream, header);
    file.setFrameBuffer(fb);
    file.writePixels(frame.height);
}

} // namespace

std::vector<unsigned char> encode_exr(const Frame& frame) {
    try {
        MemoryOStream stream;
        write_frame(frame, stream);
        return std::move(stream.data());
    } catch (const std::exception& e) {
        throw ImageError(std::string("EXR encoding failed: ") + e.what());
    }
}

void write_exr(const Frame& frame, const std::filesystem::path& path) {
    try {
        std::ofstream out(path, std::ios::binary);
        if (!out) throw ImageError(path.string() + ": cannot open for writing");
        Imf::StdOFStream stream(out, path.string().c_str());
        write_frame(frame, stream);
    } catch (const ImageError&) {
        throw;
    } catch (const std::exception& e) {
        throw ImageError(path.string() + ": " + e.what());
    }
}

Image read_exr(const std::filesystem::path& path, const std::string& layer) {
    try {
        Imf::InputFile file(path.string().c_str());
        const Imath::Box2i dw = file.header().dataWindow();
        const int w = dw.max.x - dw.min.x + 1, h = dw.max.y - dw.min.y + 1;
        Image img(w, h);
        Imf::FrameBuffer fb;
        const std::size_t xs = 3 * sizeof(float), ys = xs * std::size_t(w);
        const char* names[] = {"R", "G", "B"};
        for (int c = 0; c < 3; ++c) {
            const std::string name = layer.empty() ? names[c] : layer + "." + names[c];
            if (!file.header().channels().findChannel(name))
                throw ImageError(path.string() + ": no channel " + name);
            char* base = (char*)(img.rgb.data() + c) - std::ptrdiff_t(dw.min.x) * std::ptrdiff_t(xs) -
                         std::ptrdiff_t(dw.min.y) * std::ptrdiff_t(ys);
            fb.insert(name, Imf::Slice(Imf::FLOAT, base, xs, ys));
        }
        file.setFrameBuffer(fb);
        file.readPixels(dw.min.y, dw.max.y);
        return img;
    } catch (const ImageError&) {
        throw;
    } catch (const std::exception& e) {
        throw ImageError(path.string() + ": " + e.what());
    }
}

} // namespace pm
