#include "gltf_accessor.hpp"

#include <photonmap/error.hpp>

#include <tiny_gltf.h>

#include <cstring>
#include <limits>

namespace pm::detail {

namespace {

int component_size(int type) {
    switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_INT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    default: return 0;
    }
}

double read_component(const unsigned char* p, int type, bool normalized) {
    switch (type) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: { float v; std::memcpy(&v, p, 4); return v; }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: { std::uint32_t v; std::memcpy(&v, p, 4); return v; }
    case TINYGLTF_COMPONENT_TYPE_INT: { std::int32_t v; std::memcpy(&v, p, 4); return v; }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        std::uint16_t v; std::memcpy(&v, p, 2);
        return normalized ? v / 65535.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
        std::int16_t v; std::memcpy(&v, p, 2);
        return normalized ? std::max(v / 32767.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? p[0] / 255.0 : p[0];
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
        const auto v = std::int8_t(p[0]);
        return normalized ? std::max(v / 127.0, -1.0) : v;
    }
    default: return 0.0;
    }
}

// A validated view of `count` elements of `width` bytes inside a buffer.
struct ElementView {
    const unsigned char* base = nullptr;
    std::size_t stride = 0;
};

ElementView view_elements(const tinygltf::Model& model, int view_index, std::size_t byte_offset,
                          std::size_t count, std::size_t elem_bytes, const std::string& what) {
    if (view_index < 0 || std::size_t(view_index) >= model.bufferViews.size())
        throw SceneError(what + ": bufferView " + std::to_string(view_index) + " out of range (" +
                         std::to_string(model.bufferViews.size()) + " bufferViews)");
    const tinygltf::BufferView& view = model.bufferViews[std::size_t(view_index)];
    if (view.buffer < 0 || std::size_t(view.buffer) >= model.buffers.size())
        throw SceneError(what + ": bufferView " + std::to_string(view_index) + " names buffer " +
                         std::to_string(view.buffer) + ", out of range");
    const tinygltf::Buffer& buffer = model.buffers[std::size_t(view.buffer)];
    if (view.byteOffset > buffer.data.size() || view.byteLength > buffer.data.size() - view.byteOffset)
        throw SceneError(what + ": bufferView " + std::to_string(view_index) + " (offset " +
                         std::to_string(view.byteOffset) + ", length " + std::to_string(view.byteLength) +
                         ") exceeds buffer " + std::to_string(view.buffer) + " of " +
                         std::to_string(buffer.data.size()) + " bytes (missing or short buffer?)");
    const std::size_t stride = view.byteStride ? view.byteStride : elem_bytes;
    if (stride < elem_bytes)
        throw SceneError(what + ": byteStride " + std::to_string(stride) + " smaller than element size " +
                         std::to_string(elem_bytes));
    if (count > 0) {
        // needed = offset + stride*(count-1) + elem_bytes, checked without overflow
        if (byte_offset > view.byteLength ||
            (count - 1) > (view.byteLength - byte_offset) / stride ||
            byte_offset + stride * (count - 1) + elem_bytes > view.byteLength)
            throw SceneError(what + ": " + std::to_string(count) + " elements at offset " +
                             std::to_string(byte_offset) + " exceed bufferView " + std::to_string(view_index) +
                             " of " + std::to_string(view.byteLength) + " bytes");
    }
    return {buffer.data.data() + view.byteOffset + byte_offset, stride};
}

// Reads an accessor as doubles, `components` per element, applying sparse substitution.
std::vector<double> read_accessor(const tinygltf::Model& model, int index, int expected_type,
                                  const std::string& where) {
    const std::string what = where + ": accessor " + std::to_string(index);
    if (index < 0 || std::size_t(index) >= model.accessors.size())
        throw SceneError(where + ": accessor " + std::to_string(index) + " out of range (" +
                         std::to_string(model.accessors.size()) + " accessors)");
    const tinygltf::Accessor& acc = model.accessors[std::size_t(index)];
    if (acc.type != expected_type)
        throw SceneError(what + ": unexpected element type " + std::to_string(acc.type));
    const int csize = component_size(acc.componentType);
    if (csize == 0) throw SceneError(what + ": unknown componentType " + std::to_string(acc.componentType));
    const int ncomp = tinygltf::GetNumComponentsInType(std::uint32_t(acc.type));
    if (ncomp <= 0) throw SceneError(what + ": unknown type");
    constexpr std::size_t kMaxElements = std::size_t(1) << 28;
    if (acc.count > kMaxElements) throw SceneError(what + ": count " + std::to_string(acc.count) + " too large");

    std::vector<double> out(acc.count * std::size_t(ncomp), 0.0);
    const std::size_t elem_bytes = std::size_t(csize) * std::size_t(ncomp);
    if (acc.bufferView >= 0) {
        const ElementView ev = view_elements(model, acc.bufferView, acc.byteOffset, acc.count, elem_bytes, what);
        for (std::size_t i = 0; i < acc.count; ++i)
            for (int c = 0; c < ncomp; ++c)
                out[i * ncomp + c] = read_component(ev.base + i * ev.stride + c * csize, acc.componentType,
                                                    acc.normalized);
    }
    if (acc.sparse.isSparse) {
        const auto count = std::size_t(std::max(0, acc.sparse.count));
        if (count > acc.count) throw SceneError(what + ": sparse count exceeds accessor count");
        const int itype = acc.sparse.indices.componentType;
        const int isize = component_size(itype);
        if (isize == 0 || itype == TINYGLTF_COMPONENT_TYPE_FLOAT)
            throw SceneError(what + ": sparse indices have an invalid componentType");
        const ElementView iv = view_elements(model, acc.sparse.indices.bufferView,
                                             std::size_t(std::max(0, acc.sparse.indices.byteOffset)), count,
                                             std::size_t(isize), what + " sparse indices");
        const ElementView vv = view_elements(model, acc.sparse.values.bufferView,
                                             std::size_t(std::max(0, acc.sparse.values.byteOffset)), count,
                                             elem_bytes, what + " sparse values");
        for (std::size_t s = 0; s < count; ++s) {
            const auto target = std::size_t(read_component(iv.base + s * std::size_t(isize), itype, false));
            if (target >= acc.count)
                throw SceneError(what + ": sparse index " + std::to_string(target) + " out of range");
            for (int c = 0; c < ncomp; ++c)
                out[target * ncomp + c] = read_component(vv.base + s * elem_bytes + c * csize, acc.componentType,
                                                         acc.normalized);
        }
    }
    return out;
}

} // namespace

std::vector<glm::vec3> read_vec3_accessor(const tinygltf::Model& model, int accessor, const std::string& where) {
    const std::vector<double> raw = read_accessor(model, accessor, TINYGLTF_TYPE_VEC3, where);
    std::vector<glm::vec3> out(raw.size() / 3);
    for (std::size_t i = 0; i < out.size(); ++i) {
        out[i] = {float(raw[3 * i]), float(raw[3 * i + 1]), float(raw[3 * i + 2])};
        for (int c = 0; c < 3; ++c)
            if (!std::isfinite(out[i][c]))
                throw SceneError(where + ": accessor " + std::to_string(accessor) + " element " +
                                 std::to_string(i) + " is not finite");
    }
    return out;
}

std::vector<float> read_attribute_accessor(const tinygltf::Model& model, int accessor, int& components,
                                           const std::string& where) {
    if (accessor < 0 || std::size_t(accessor) >= model.accessors.size())
        throw SceneError(where + ": accessor " + std::to_string(accessor) + " out of range (" +
                         std::to_string(model.accessors.size()) + " accessors)");
    const tinygltf::Accessor& acc = model.accessors[std::size_t(accessor)];
    if (acc.type != TINYGLTF_TYPE_VEC2 && acc.type != TINYGLTF_TYPE_VEC3 && acc.type != TINYGLTF_TYPE_VEC4)
        throw SceneError(where + ": accessor " + std::to_string(accessor) + " must be VEC2, VEC3 or VEC4");
    components = tinygltf::GetNumComponentsInType(std::uint32_t(acc.type));
    const std::vector<double> raw = read_accessor(model, accessor, acc.type, where);
    std::vector<float> out(raw.size());
    for (std::size_t i = 0; i < raw.size(); ++i) {
        out[i] = float(raw[i]);
        if (!std::isfinite(out[i]))
            throw SceneError(where + ": accessor " + std::to_string(accessor) + " element " +
                             std::to_string(i / std::size_t(components)) + " is not finite");
    }
    return out;
}

std::vector<std::uint32_t> read_index_accessor(const tinygltf::Model& model, int accessor, const std::string& where) {
    if (accessor >= 0 && std::size_t(accessor) < model.accessors.size()) {
        const int ct = model.accessors[std::size_t(accessor)].componentType;
        if (ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
            ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
            throw SceneError(where + ": index accessor " + std::to_string(accessor) +
                             " must be an unsigned integer type");
    }
    const std::vector<double> raw = read_accessor(model, accessor, TINYGLTF_TYPE_SCALAR, where);
    std::vector<std::uint32_t> out(raw.size());
    for (std::size_t i = 0; i < raw.size(); ++i) out[i] = std::uint32_t(raw[i]);
    return out;
}

} // namespace pm::detail
