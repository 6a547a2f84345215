#pragma once
// Builds small self-contained glTF scenes in memory for tests: quads, boxes,
// spheres, punctual lights, cameras and the conventions' materials.
#include <photonmap/scene.hpp>

#include <nlohmann/json.hpp>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

namespace pm::test {

class GltfBuilder {
public:
    GltfBuilder() {
        m_doc["asset"] = {{"version", "2.0"}};
        m_doc["scenes"] = nlohmann::json::array({{{"nodes", nlohmann::json::array()}}});
        m_doc["scene"] = 0;
        for (const char* k : {"nodes", "meshes", "materials", "accessors", "bufferViews", "cameras"})
            m_doc[k] = nlohmann::json::array();
        for (const char* k : {"images", "samplers", "textures"}) m_doc[k] = nlohmann::json::array();
    }

    // Lambertian (the conventions' metallic 0, roughness 1, specularFactor 0).
    int diffuse(glm::vec3 albedo, bool double_sided = true) {
        return material({{"pbrMetallicRoughness", {{"baseColorFactor", {albedo.x, albedo.y, albedo.z, 1.0}},
                                                   {"metallicFactor", 0.0}, {"roughnessFactor", 1.0}}},
                         {"doubleSided", double_sided},
                         {"extensions", {{"KHR_materials_specular", {{"specularFactor", 0.0}}}}}});
    }
    int mirror(glm::vec3 color = glm::vec3(1.0f), float roughness = 0.0f) {
        return material({{"pbrMetallicRoughness", {{"baseColorFactor", {color.x, color.y, color.z, 1.0}},
                                                   {"metallicFactor", 1.0}, {"roughnessFactor", roughness}}},
                         {"doubleSided", true}});
    }
    int glass(float ior, bool solid = true) {
        nlohmann::json ext = {{"KHR_materials_transmission", {{"transmissionFactor", 1.0}}},
                              {"KHR_materials_ior", {{"ior", ior}}}};
        if (solid) ext["KHR_materials_volume"] = {{"thicknessFactor", 1.0}};
        return material({{"pbrMetallicRoughness",
                          {{"baseColorFactor", {1, 1, 1, 1}}, {"metallicFactor", 0.0}, {"roughnessFactor", 0.0}}},
                         {"extensions", ext}});
    }
    // Emits radiance L (and reflects `albedo` diffusely), one-sided unless double_sided.
    int emissive(glm::vec3 radiance, glm::vec3 albedo = glm::vec3(0.0f), bool double_sided = false) {
        const float m = std::max(radiance.x, std::max(radiance.y, radiance.z));
        const glm::vec3 f = m > 0 ? radiance / m : glm::vec3(0.0f);
        return material({{"pbrMetallicRoughness", {{"baseColorFactor", {albedo.x, albedo.y, albedo.z, 1.0}},
                                                   {"metallicFactor", 0.0}, {"roughnessFactor", 1.0}}},
                         {"emissiveFactor", {f.x, f.y, f.z}},
                         {"doubleSided", double_sided},
                         {"extensions", {{"KHR_materials_emissive_strength", {{"emissiveStrength", m}},},
                                         {"KHR_materials_specular", {{"specularFactor", 0.0}}}}}});
    }

    // Merges `fields` (translation, rotation, scale or matrix: a mirroring
    // transform, say) into the node the last mesh, light or camera call added.
    void set_last_node(const nlohmann::json& fields) { m_doc["nodes"].back().update(fields); }

    // Any glTF material object, as written (for inputs the helpers above cannot express).
    int raw_material(nlohmann::json m) { return material(std::move(m)); }

    // Triangles in world space; CCW = front.
    void mesh(const std::vector<glm::vec3>& positions, const std::vector<std::uint32_t>& indices, int material,
              const std::vector<glm::vec3>& normals = {}) {
        nlohmann::json attrs = {{"POSITION", vec3_accessor(positions, true)}};
        if (!normals.empty()) attrs["NORMAL"] = vec3_accessor(normals, false);
        const int idx = index_accessor(indices);
        m_doc["meshes"].push_back({{"primitives", {{{"attributes", attrs}, {"indices", idx}, {"material", material}}}}});
        add_node({{"mesh", int(m_doc["meshes"].size()) - 1}});
    }

    // Quad a, b, c, d (CCW seen from the front).
    void quad(glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d, int material) {
        mesh({a, b, c, d}, {0, 1, 2, 0, 2, 3}, material);
    }

    // Triangles with any further attributes ("TEXCOORD_0" -> accessor index, ...).
    void mesh_with(const std::vector<glm::vec3>& positions, const std::vector<std::uint32_t>& indices, int material,
                   nlohmann::json attributes) {
        attributes["POSITION"] = vec3_accessor(positions, true);
        const int idx = index_accessor(indices);
        m_doc["meshes"].push_back(
            {{"primitives", {{{"attributes", attributes}, {"indices", idx}, {"material", material}}}}});
        add_node({{"mesh", int(m_doc["meshes"].size()) - 1}});
    }
    // Accessors for attributes: float VEC2 / VEC3 / VEC4, or normalised unsigned bytes.
    int float_accessor(const std::vector<float>& v, int components) {
        static const char* types[] = {"", "SCALAR", "VEC2", "VEC3", "VEC4"};
        m_doc["accessors"].push_back({{"bufferView", view(v.data(), v.size() * 4)}, {"componentType", 5126},
                                      {"count", v.size() / std::size_t(components)}, {"type", types[components]}});
        return int(m_doc["accessors"].size()) - 1;
    }
    int unorm8_accessor(const std::vector<std::uint8_t>& v, int components) {
        static const char* types[] = {"", "SCALAR", "VEC2", "VEC3", "VEC4"};
        // Vertex attribute elements are 4-byte aligned: pad each element.
        const std::size_t stride = (std::size_t(components) + 3) / 4 * 4;
        std::vector<std::uint8_t> padded(v.size() / std::size_t(components) * stride, 0);
        for (std::size_t i = 0; i < v.size(); ++i)
            padded[i / std::size_t(components) * stride + i % std::size_t(components)] = v[i];
        const int bv = view(padded.data(), padded.size());
        if (stride != std::size_t(components)) m_doc["bufferViews"][bv]["byteStride"] = stride;
        m_doc["accessors"].push_back({{"bufferView", bv}, {"componentType", 5121}, {"normalized", true},
                                      {"count", v.size() / std::size_t(components)}, {"type", types[components]}});
        return int(m_doc["accessors"].size()) - 1;
    }

    // An image embedded as a PNG (8 or 16 bits per channel, RGBA, row 0 at the
    // top) and a texture using it with `sampler` (a glTF sampler object).
    int png_texture(int width, int height, const std::vector<std::uint16_t>& rgba, int bits,
                    nlohmann::json sampler = nlohmann::json::object()) {
        const std::vector<unsigned char> png = encode_png(width, height, rgba, bits);
        const int bv = view(png.data(), png.size());
        m_doc["images"].push_back({{"bufferView", bv}, {"mimeType", "image/png"}});
        m_doc["samplers"].push_back(std::move(sampler));
        m_doc["textures"].push_back({{"source", int(m_doc["images"].size()) - 1},
                                     {"sampler", int(m_doc["samplers"].size()) - 1}});
        return int(m_doc["textures"].size()) - 1;
    }

    // Axis-aligned box with faces pointing inwards (a closed room) or outwards.
    void box(glm::vec3 lo, glm::vec3 hi, int material, bool inward) {
        const glm::vec3 p[8] = {{lo.x, lo.y, lo.z}, {hi.x, lo.y, lo.z}, {hi.x, hi.y, lo.z}, {lo.x, hi.y, lo.z},
                                {lo.x, lo.y, hi.z}, {hi.x, lo.y, hi.z}, {hi.x, hi.y, hi.z}, {lo.x, hi.y, hi.z}};
        // Outward CCW faces.
        const int f[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 4, 7, 3}, {1, 2, 6, 5}, {0, 1, 5, 4}, {3, 7, 6, 2}};
        std::vector<glm::vec3> pos;
        std::vector<std::uint32_t> idx;
        for (const auto& face : f) {
            const auto base = std::uint32_t(pos.size());
            for (int i = 0; i < 4; ++i) pos.push_back(p[face[i]]);
            if (inward) idx.insert(idx.end(), {base, base + 2, base + 1, base, base + 3, base + 2});
            else idx.insert(idx.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
        }
        mesh(pos, idx, material);
    }

    // UV sphere with smooth normals, CCW seen from the side its normals face;
    // `inward` flips winding and normals. `wound_against_normals` reverses every
    // triangle but keeps the normals (an exporter's inside-out sphere).
    void sphere(glm::vec3 center, float radius, int material, int segments = 48, bool inward = false,
                bool wound_against_normals = false) {
        std::vector<glm::vec3> pos, nrm;
        std::vector<std::uint32_t> idx;
        const int rings = segments / 2;
        for (int r = 0; r <= rings; ++r)
            for (int s = 0; s <= segments; ++s) {
                const float th = float(M_PI) * r / rings, ph = 2.0f * float(M_PI) * s / segments;
                const glm::vec3 n(std::sin(th) * std::cos(ph), std::cos(th), std::sin(th) * std::sin(ph));
                pos.push_back(center + radius * n);
                nrm.push_back(inward ? -n : n);
            }
        for (int r = 0; r < rings; ++r)
            for (int s = 0; s < segments; ++s) {
                const auto a = std::uint32_t(r * (segments + 1) + s), b = a + 1,
                           c = std::uint32_t((r + 1) * (segments + 1) + s), d = c + 1;
                if (inward != wound_against_normals) idx.insert(idx.end(), {a, c, b, b, c, d});
                else idx.insert(idx.end(), {a, b, c, b, d, c});
            }
        mesh(pos, idx, material, nrm);
    }

    void point_light(glm::vec3 position, glm::vec3 color, float intensity) {
        add_light({{"type", "point"}, {"color", {color.x, color.y, color.z}}, {"intensity", intensity}},
                  {{"translation", {position.x, position.y, position.z}}});
    }
    // Spot/directional lights shine along the node's -Z; `rotation` is a glTF quaternion (x, y, z, w).
    void spot_light(glm::vec3 position, std::array<float, 4> rotation, float intensity, float inner, float outer) {
        add_light({{"type", "spot"}, {"color", {1, 1, 1}}, {"intensity", intensity},
                   {"spot", {{"innerConeAngle", inner}, {"outerConeAngle", outer}}}},
                  {{"translation", {position.x, position.y, position.z}},
                   {"rotation", {rotation[0], rotation[1], rotation[2], rotation[3]}}});
    }
    void directional_light(std::array<float, 4> rotation, float intensity) {
        add_light({{"type", "directional"}, {"color", {1, 1, 1}}, {"intensity", intensity}},
                  {{"rotation", {rotation[0], rotation[1], rotation[2], rotation[3]}}});
    }

    // A camera at eye looking along -Z after `rotation`.
    void camera(glm::vec3 eye, std::array<float, 4> rotation, float yfov) {
        m_doc["cameras"].push_back({{"type", "perspective"}, {"perspective", {{"yfov", yfov}, {"znear", 0.001}}}});
        add_node({{"camera", int(m_doc["cameras"].size()) - 1}, {"translation", {eye.x, eye.y, eye.z}},
                  {"rotation", {rotation[0], rotation[1], rotation[2], rotation[3]}}});
    }

    // An orthographic camera (frame 2 ymag high) at eye looking along -Z after `rotation`.
    void ortho_camera(glm::vec3 eye, std::array<float, 4> rotation, float ymag) {
        m_doc["cameras"].push_back({{"type", "orthographic"},
                                    {"orthographic", {{"xmag", ymag}, {"ymag", ymag}, {"znear", 0.0}, {"zfar", 100.0}}}});
        add_node({{"camera", int(m_doc["cameras"].size()) - 1}, {"translation", {eye.x, eye.y, eye.z}},
                  {"rotation", {rotation[0], rotation[1], rotation[2], rotation[3]}}});
    }

    std::string json() const {
        nlohmann::json doc = m_doc;
        doc["buffers"] = {{{"byteLength", m_bin.size()}, {"uri", "data:application/octet-stream;base64," + base64(m_bin)}}};
        if (!m_lights.empty()) {
            doc["extensions"]["KHR_lights_punctual"]["lights"] = m_lights;
        }
        doc["extensionsUsed"] = {"KHR_lights_punctual", "KHR_materials_emissive_strength", "KHR_materials_specular",
                                 "KHR_materials_transmission", "KHR_materials_ior", "KHR_materials_volume",
                                 "KHR_texture_transform", "EXT_mesh_gpu_instancing", "KHR_materials_unlit"};
        // glTF arrays must not be empty (a scene without cameras has no "cameras").
        for (auto it = doc.begin(); it != doc.end();) it = it->is_array() && it->empty() ? doc.erase(it) : std::next(it);
        return doc.dump();
    }

    std::shared_ptr<const Scene> load() const {
        return load(LoadOptions{.allow_external_files = false, .source_name = "test scene"});
    }
    std::shared_ptr<const Scene> load(const LoadOptions& options) const {
        const std::string text = json();
        return Scene::load_from_memory({reinterpret_cast<const unsigned char*>(text.data()), text.size()}, options);
    }

private:
    int material(nlohmann::json m) {
        m_doc["materials"].push_back(std::move(m));
        return int(m_doc["materials"].size()) - 1;
    }
    void add_node(nlohmann::json node) {
        m_doc["nodes"].push_back(std::move(node));
        m_doc["scenes"][0]["nodes"].push_back(int(m_doc["nodes"].size()) - 1);
    }
    void add_light(nlohmann::json light, nlohmann::json node) {
        m_lights.push_back(std::move(light));
        node["extensions"] = {{"KHR_lights_punctual", {{"light", int(m_lights.size()) - 1}}}};
        add_node(std::move(node));
    }
    int view(const void* data, std::size_t bytes) {
        while (m_bin.size() % 4) m_bin.push_back(0);
        const std::size_t offset = m_bin.size();
        m_bin.resize(offset + bytes);
        std::memcpy(m_bin.data() + offset, data, bytes);
        m_doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", bytes}});
        return int(m_doc["bufferViews"].size()) - 1;
    }
    int vec3_accessor(const std::vector<glm::vec3>& v, bool minmax) {
        nlohmann::json acc = {{"bufferView", view(v.data(), v.size() * 12)}, {"componentType", 5126},
                              {"count", v.size()}, {"type", "VEC3"}};
        if (minmax) {
            glm::vec3 lo(INFINITY), hi(-INFINITY);
            for (const auto& p : v) {
                lo = glm::min(lo, p);
                hi = glm::max(hi, p);
            }
            acc["min"] = {lo.x, lo.y, lo.z};
            acc["max"] = {hi.x, hi.y, hi.z};
        }
        m_doc["accessors"].push_back(acc);
        return int(m_doc["accessors"].size()) - 1;
    }
    int index_accessor(const std::vector<std::uint32_t>& idx) {
        m_doc["accessors"].push_back({{"bufferView", view(idx.data(), idx.size() * 4)}, {"componentType", 5125},
                                      {"count", idx.size()}, {"type", "SCALAR"}});
        return int(m_doc["accessors"].size()) - 1;
    }
    // PNG with stored (uncompressed) deflate blocks: enough for test images,
    // and it can write 16-bit channels.
    static std::vector<unsigned char> encode_png(int w, int h, const std::vector<std::uint16_t>& rgba, int bits) {
        std::vector<unsigned char> raw;
        for (int y = 0; y < h; ++y) {
            raw.push_back(0); // filter: none
            for (int x = 0; x < w * 4; ++x) {
                const std::uint16_t v = rgba[std::size_t(y) * std::size_t(w) * 4 + std::size_t(x)];
                if (bits == 16) raw.push_back(std::uint8_t(v >> 8));
                raw.push_back(std::uint8_t(v & 0xff));
            }
        }
        std::vector<unsigned char> z = {0x78, 0x01};
        for (std::size_t i = 0; i < raw.size() || i == 0; i += 65535) {
            const std::size_t n = std::min<std::size_t>(65535, raw.size() - i);
            z.push_back(i + n >= raw.size() ? 1 : 0);
            z.insert(z.end(), {std::uint8_t(n & 0xff), std::uint8_t(n >> 8), std::uint8_t(~n & 0xff),
                               std::uint8_t((~n >> 8) & 0xff)});
            z.insert(z.end(), raw.begin() + std::ptrdiff_t(i), raw.begin() + std::ptrdiff_t(i + n));
            if (n == 0) break;
        }
        std::uint32_t a = 1, b = 0;
        for (const unsigned char c : raw) a = (a + c) % 65521, b = (b + a) % 65521;
        put32(z, (b << 16) | a);
        std::vector<unsigned char> out = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
        std::vector<unsigned char> ihdr;
        put32(ihdr, std::uint32_t(w));
        put32(ihdr, std::uint32_t(h));
        ihdr.insert(ihdr.end(), {std::uint8_t(bits), 6, 0, 0, 0}); // RGBA
        chunk(out, "IHDR", ihdr);
        chunk(out, "IDAT", z);
        chunk(out, "IEND", {});
        return out;
    }
    static void put32(std::vector<unsigned char>& v, std::uint32_t x) {
        v.insert(v.end(), {std::uint8_t(x >> 24), std::uint8_t(x >> 16), std::uint8_t(x >> 8), std::uint8_t(x)});
    }
    static void chunk(std::vector<unsigned char>& out, const char* type, const std::vector<unsigned char>& data) {
        put32(out, std::uint32_t(data.size()));
        std::vector<unsigned char> body(type, type + 4);
        body.insert(body.end(), data.begin(), data.end());
        std::uint32_t crc = 0xffffffffu;
        for (const unsigned char c : body) {
            crc ^= c;
            for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
        }
        out.insert(out.end(), body.begin(), body.end());
        put32(out, ~crc);
    }

    static std::string base64(const std::vector<unsigned char>& in) {
        static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
        std::string out;
        std::size_t i = 0;
        for (; i + 2 < in.size(); i += 3) {
            const unsigned v = (in[i] << 16) | (in[i + 1] << 8) | in[i + 2];
            out += {t[v >> 18], t[(v >> 12) & 63], t[(v >> 6) & 63], t[v & 63]};
        }
        if (i + 1 == in.size()) {
            const unsigned v = in[i] << 16;
            out += {t[v >> 18], t[(v >> 12) & 63], '=', '='};
        } else if (i + 2 == in.size()) {
            const unsigned v = (in[i] << 16) | (in[i + 1] << 8);
            out += {t[v >> 18], t[(v >> 12) & 63], t[(v >> 6) & 63], '='};
        }
        return out;
    }

    nlohmann::json m_doc;
    mutable nlohmann::json m_lights = nlohmann::json::array();
    std::vector<unsigned char> m_bin;
};

// Quaternion (x, y, z, w) turning -Z towards `dir` (unit).
inline std::array<float, 4> look_rotation(glm::vec3 dir) {
    const glm::vec3 from(0, 0, -1);
    const float c = glm::dot(from, dir);
    if (c < -0.999999f) return {0, 1, 0, 0}; // half turn about Y
    const glm::vec3 axis = glm::cross(from, dir);
    const float w = std::sqrt((1.0f + c) * 0.5f), s = 0.5f / w;
    return {axis.x * s, axis.y * s, axis.z * s, w};
}

} // namespace pm::test
