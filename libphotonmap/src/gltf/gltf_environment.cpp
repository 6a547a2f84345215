#include "gltf_environment.hpp"

#include <photonmap/error.hpp>

#include <tiny_gltf.h>

#include <cmath>

namespace pm::detail {

namespace {

// The element is the exact JSON path, so a client can point at the field.
[[noreturn]] void fail(const std::string& element, const std::string& message) {
    throw SceneError(element + ": " + message, ErrorLocation{"", element});
}

} // namespace

std::optional<Environment> read_gltf_environment(const tinygltf::Model& model, int scene) {
    if (scene < 0 || std::size_t(scene) >= model.scenes.size()) return std::nullopt;
    const tinygltf::Value& extras = model.scenes[std::size_t(scene)].extras;
    if (!extras.IsObject() || !extras.Has("photonmap_environment")) return std::nullopt;
    const std::string where = "scenes[" + std::to_string(scene) + "].extras.photonmap_environment";
    const tinygltf::Value& env = extras.Get("photonmap_environment");
    if (!env.IsObject()) fail(where, "must be an object");

    Environment out;
    if (env.Has("radiance")) {
        const tinygltf::Value& r = env.Get("radiance");
        if (!r.IsArray() || r.ArrayLen() != 3) fail(where + ".radiance", "expected [r, g, b]");
        for (int c = 0; c < 3; ++c) {
            const tinygltf::Value& v = r.Get(c);
            const double x = v.IsNumber() ? v.GetNumberAsDouble() : -1.0;
            if (!std::isfinite(x) || x < 0.0 || x > 1e30)
                fail(where + ".radiance[" + std::to_string(c) + "]", "must be a finite number >= 0");
            out.radiance[c] = float(x);
        }
    }
    if (env.Has("bufferView")) {
        const tinygltf::Value& v = env.Get("bufferView");
        const int index = v.IsInt() ? v.GetNumberAsInt() : -1;
        if (index < 0 || std::size_t(index) >= model.bufferViews.size())
            fail(where + ".bufferView", "not an index into bufferViews");
        const tinygltf::BufferView& view = model.bufferViews[std::size_t(index)];
        if (view.buffer < 0 || std::size_t(view.buffer) >= model.buffers.size())
            fail(where + ".bufferView", "bufferView " + std::to_string(index) + " has no buffer");
        const std::vector<unsigned char>& data = model.buffers[std::size_t(view.buffer)].data;
        if (view.byteOffset > data.size() || view.byteLength > data.size() - view.byteOffset)
            fail(where + ".bufferView", "bufferView " + std::to_string(index) + " does not fit its buffer");
        out.image_bytes.assign(data.begin() + std::ptrdiff_t(view.byteOffset),
                               data.begin() + std::ptrdiff_t(view.byteOffset + view.byteLength));
        if (out.image_bytes.empty()) fail(where + ".bufferView", "empty");
    }
    return out;
}

} // namespace pm::detail
