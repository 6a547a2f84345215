#include "gltf_instances.hpp"

#include "gltf_accessor.hpp"
#include "gltf_element_error.hpp"

#include <tiny_gltf.h>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>

#include <cmath>
#include <optional>

namespace pm::detail {

namespace {

struct Attribute {
    int accessor = -1;
    std::string path; // "nodes[3].extensions.EXT_mesh_gpu_instancing.attributes.ROTATION → accessors[4]"
};

std::optional<Attribute> attribute(const tinygltf::Value& attributes, const char* name, const std::string& at) {
    if (!attributes.Has(name)) return std::nullopt;
    const tinygltf::Value& v = attributes.Get(name);
    const std::string path = at + "." + name;
    if (!v.IsInt() && !v.IsNumber()) fail(path, path + ": must be an accessor index");
    const int index = v.IsInt() ? v.Get<int>() : int(v.GetNumberAsDouble());
    return Attribute{index, path + " → accessors[" + std::to_string(index) + "]"};
}

// Reads the attribute (its errors name it), checking its count against the others'.
template <class Read>
auto read_checked(const Attribute& a, std::size_t& count, bool& counted, Read read) {
    auto values = at_element(a.path, read);
    if (counted && values.size() != count)
        fail(a.path, a.path + ": " + std::to_string(values.size()) + " instances, other attributes have " +
                         std::to_string(count));
    count = values.size();
    counted = true;
    return values;
}

} // namespace

std::vector<glm::mat4> read_instance_transforms(const tinygltf::Model& model, const tinygltf::Value& extension,
                                                const std::string& node_path) {
    const std::string at = node_path + ".extensions.EXT_mesh_gpu_instancing.attributes";
    if (!extension.IsObject() || !extension.Has("attributes") || !extension.Get("attributes").IsObject())
        fail(at, at + ": EXT_mesh_gpu_instancing needs an attributes object");
    const tinygltf::Value& attributes = extension.Get("attributes");
    const auto t = attribute(attributes, "TRANSLATION", at);
    const auto r = attribute(attributes, "ROTATION", at);
    const auto s = attribute(attributes, "SCALE", at);
    if (!t && !r && !s) fail(at, at + ": none of TRANSLATION, ROTATION, SCALE");

    std::size_t count = 0;
    bool counted = false;
    std::vector<glm::vec3> translations, scales;
    std::vector<glm::quat> rotations;
    if (t) translations = read_checked(*t, count, counted, [&] { return read_vec3_accessor(model, t->accessor, t->path); });
    if (s) scales = read_checked(*s, count, counted, [&] { return read_vec3_accessor(model, s->accessor, s->path); });
    if (r)
        rotations = read_checked(*r, count, counted, [&] {
            int components = 0;
            const std::vector<float> raw = read_attribute_accessor(model, r->accessor, components, r->path);
            if (components != 4) fail(r->path, r->path + ": ROTATION must be VEC4 (a quaternion x, y, z, w)");
            std::vector<glm::quat> q(raw.size() / 4);
            for (std::size_t i = 0; i < q.size(); ++i) {
                // glTF stores x, y, z, w; glm::quat's constructor takes w first.
                const glm::quat v(raw[4 * i + 3], raw[4 * i], raw[4 * i + 1], raw[4 * i + 2]);
                const float len = glm::length(v);
                if (!(len > 1e-6f)) fail(r->path, r->path + ": instance " + std::to_string(i) + " has a zero-length rotation");
                q[i] = v / len;
            }
            return q;
        });

    std::vector<glm::mat4> out(count);
    for (std::size_t i = 0; i < count; ++i) {
        const glm::vec3 tr = t ? translations[i] : glm::vec3(0.0f);
        const glm::quat q = r ? rotations[i] : glm::quat(1.0f, 0.0f, 0.0f, 0.0f);
        const glm::vec3 sc = s ? scales[i] : glm::vec3(1.0f);
        out[i] = glm::translate(glm::mat4(1.0f), tr) * glm::mat4_cast(q) * glm::scale(glm::mat4(1.0f), sc);
        for (int c = 0; c < 4; ++c)
            for (int k = 0; k < 4; ++k)
                if (!std::isfinite(out[i][c][k]))
                    fail(at, at + ": instance " + std::to_string(i) + " has a non-finite transform");
    }
    return out;
}

} // namespace pm::detail
