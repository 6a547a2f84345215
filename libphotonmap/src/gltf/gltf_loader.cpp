#include "gltf_loader.hpp"

#include "gltf_accessor.hpp"
#include "gltf_element_error.hpp"
#include "gltf_environment.hpp"
#include "gltf_instances.hpp"
#include "gltf_model.hpp"
#include "gltf_tangents.hpp"
#include "gltf_textures.hpp"
#include "gltf_validation.hpp"
#include "material_mapping.hpp"
#include <photonmap/error.hpp>

#include <tiny_gltf.h>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <set>

namespace pm::detail {

namespace {

const std::set<std::string> kSupportedExtensions = {
    "KHR_lights_punctual",        "KHR_materials_emissive_strength", "KHR_materials_transmission",
    "KHR_materials_ior",          "KHR_materials_volume",            "KHR_materials_specular",
    "KHR_texture_transform",      "KHR_mesh_quantization",           "KHR_materials_unlit"};

constexpr int kMaxNodeDepth = 256;

double number(const tinygltf::Value& obj, const char* key, double fallback) {
    if (!obj.IsObject() || !obj.Has(key)) return fallback;
    const tinygltf::Value& v = obj.Get(key);
    return v.IsNumber() ? v.GetNumberAsDouble() : fallback;
}

glm::vec3 vec3_or(const tinygltf::Value& obj, const char* key, glm::vec3 fallback) {
    if (!obj.IsObject() || !obj.Has(key)) return fallback;
    const tinygltf::Value& v = obj.Get(key);
    if (!v.IsArray() || v.ArrayLen() < 3) return fallback;
    glm::vec3 out;
    for (int i = 0; i < 3; ++i) out[i] = v.Get(i).IsNumber() ? float(v.Get(i).GetNumberAsDouble()) : fallback[i];
    return out;
}

const tinygltf::Value* extension(const tinygltf::ExtensionMap& map, const char* name) {
    const auto it = map.find(name);
    return it == map.end() ? nullptr : &it->second;
}

std::string index_path(const char* collection, std::size_t i) {
    return std::string(collection) + "[" + std::to_string(i) + "]";
}

// "meshes[3].primitives[0].attributes.POSITION -> accessors[7]": where the
// reference is, then what it names.
std::string accessor_ref(const std::string& at, int accessor) {
    return at + " → accessors[" + std::to_string(accessor) + "]";
}

bool finite(const glm::mat4& m) {
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r)
            if (!std::isfinite(m[c][r])) return false;
    return true;
}

glm::mat4 local_transform(const tinygltf::Node& node, const std::string& where) {
    glm::mat4 m(1.0f);
    if (!node.matrix.empty()) {
        if (node.matrix.size() != 16) throw SceneError(where + ": matrix must have 16 numbers");
        for (int i = 0; i < 16; ++i) glm::value_ptr(m)[i] = float(node.matrix[std::size_t(i)]);
    } else {
        glm::vec3 t(0.0f), s(1.0f);
        glm::quat q(1.0f, 0.0f, 0.0f, 0.0f);
        if (!node.translation.empty()) {
            if (node.translation.size() != 3) throw SceneError(where + ": translation must have 3 numbers");
            t = {float(node.translation[0]), float(node.translation[1]), float(node.translation[2])};
        }
        if (!node.rotation.empty()) {
            if (node.rotation.size() != 4) throw SceneError(where + ": rotation must have 4 numbers");
            // glTF stores x, y, z, w; glm::quat's constructor takes w first.
            q = glm::quat(float(node.rotation[3]), float(node.rotation[0]), float(node.rotation[1]),
                          float(node.rotation[2]));
            const float len = glm::length(q);
            if (!(len > 1e-6f)) throw SceneError(where + ": rotation quaternion has zero length");
            q = q / len;
        }
        if (!node.scale.empty()) {
            if (node.scale.size() != 3) throw SceneError(where + ": scale must have 3 numbers");
            s = {float(node.scale[0]), float(node.scale[1]), float(node.scale[2])};
        }
        m = glm::translate(glm::mat4(1.0f), t) * glm::mat4_cast(q) * glm::scale(glm::mat4(1.0f), s);
    }
    if (!finite(m)) throw SceneError(where + ": transform is not finite");
    return m;
}

class Builder {
public:
    Builder(const tinygltf::Model& model, const PreparedGltf& prepared, SceneData& out, std::size_t max_texture_bytes)
        : m_model(model), m_out(out),
          m_textures(model, prepared.images, prepared.image_mime, out, max_texture_bytes) {}

    void run() {
        check_extensions();
        map_materials();
        std::vector<int> roots;
        if (!m_model.scenes.empty()) {
            int s = m_model.defaultScene >= 0 ? m_model.defaultScene : 0;
            if (std::size_t(s) >= m_model.scenes.size())
                fail("scene", "scene " + std::to_string(s) + " out of range (" +
                                 std::to_string(m_model.scenes.size()) + " scenes)");
            roots = m_model.scenes[std::size_t(s)].nodes;
            m_out.gltf_environment_element = index_path("scenes", std::size_t(s)) + ".extras.photonmap_environment";
            m_out.gltf_environment = at_element(m_out.gltf_environment_element,
                                                [&] { return read_gltf_environment(m_model, s); }); // gltf_environment.hpp
            if (m_out.gltf_environment && m_out.gltf_environment->has_image())
                m_out.gltf_environment_element += ".bufferView";
        } else {
            // No scene: render every node that is nobody's child.
            std::vector<bool> is_child(m_model.nodes.size(), false);
            for (const auto& n : m_model.nodes)
                for (int c : n.children)
                    if (c >= 0 && std::size_t(c) < is_child.size()) is_child[std::size_t(c)] = true;
            for (std::size_t i = 0; i < m_model.nodes.size(); ++i)
                if (!is_child[i]) roots.push_back(int(i));
        }
        std::vector<bool> on_path(m_model.nodes.size(), false);
        for (int r : roots) visit(r, glm::mat4(1.0f), on_path, 0);
        m_degenerate.report(m_out.warnings, "degenerate triangle(s) dropped");
        m_turned.report(m_out.warnings, "triangle(s) wound against their NORMALs turned to face the normals' way");
        drop_unused_default_material();
    }

private:
    // Counts of one kind of triangle fix-up per primitive, reported as one
    // warning: a mesh on many nodes, or many primitives, would otherwise
    // repeat the same line for each.
    class FixupTally {
    public:
        void add(const std::string& where, std::size_t count) {
            if (count == 0) return;
            total += count;
            ++instances;
            for (Group& g : groups)
                if (g.where == where) {
                    g.count += count;
                    ++g.instances;
                    return;
                }
            groups.push_back({where, count, 1});
        }
        void report(std::vector<std::string>& warnings, const std::string& what) const {
            if (instances == 0) return;
            if (instances == 1) {
                warnings.push_back(groups[0].where + ": " + std::to_string(total) + " " + what);
                return;
            }
            constexpr std::size_t kNamed = 4;
            std::string text = std::to_string(total) + " " + what + " in " + std::to_string(instances) +
                               " primitive instances: ";
            for (std::size_t i = 0; i < std::min(kNamed, groups.size()); ++i) {
                const Group& g = groups[i];
                text += (i ? ", " : "") + g.where + " (" + std::to_string(g.count) +
                        (g.instances > 1 ? " over " + std::to_string(g.instances) + " instances" : "") + ")";
            }
            if (groups.size() > kNamed) text += " and " + std::to_string(groups.size() - kNamed) + " more primitives";
            warnings.push_back(text);
        }

    private:
        struct Group {
            std::string where;
            std::size_t count = 0, instances = 0;
        };
        std::vector<Group> groups;
        std::size_t total = 0, instances = 0;
    };

    // The glTF default material is listed (Scene::materials, `photonmap
    // info`) only when some primitive has no material of its own. It is the
    // last one, so dropping it moves no other index.
    void drop_unused_default_material() {
        for (const TriangleMesh& m : m_out.meshes)
            if (m.material == m_default_material) return;
        m_out.materials.pop_back();
        m_out.material_textures.pop_back();
    }

    void check_extensions() {
        for (const std::string& ext : m_model.extensionsRequired)
            if (!kSupportedExtensions.count(ext)) fail("extensionsRequired", "required extension " + ext + " is not supported");
    }

    void map_materials() {
        for (std::size_t i = 0; i < m_model.materials.size(); ++i) {
            const tinygltf::Material& src = m_model.materials[i];
            const std::string where = "material " + std::to_string(i) + (src.name.empty() ? "" : " '" + src.name + "'");
            GltfMaterialInput in;
            in.name = src.name;
            const auto& pbr = src.pbrMetallicRoughness;
            if (pbr.baseColorFactor.size() >= 3)
                in.base_color = {float(pbr.baseColorFactor[0]), float(pbr.baseColorFactor[1]),
                                 float(pbr.baseColorFactor[2])};
            in.metallic = float(pbr.metallicFactor);
            in.roughness = float(pbr.roughnessFactor);
            if (src.emissiveFactor.size() >= 3)
                in.emissive = {float(src.emissiveFactor[0]), float(src.emissiveFactor[1]),
                               float(src.emissiveFactor[2])};
            in.double_sided = src.doubleSided;
            if (const auto* e = extension(src.extensions, "KHR_materials_emissive_strength"))
                in.emissive_strength = float(number(*e, "emissiveStrength", 1.0));
            if (const auto* e = extension(src.extensions, "KHR_materials_transmission"))
                in.transmission = float(number(*e, "transmissionFactor", 0.0));
            if (const auto* e = extension(src.extensions, "KHR_materials_ior"))
                in.ior = float(number(*e, "ior", 1.5));
            if (const auto* e = extension(src.extensions, "KHR_materials_volume")) {
                in.has_volume = true;
                in.thickness = float(number(*e, "thicknessFactor", 0.0));
                in.attenuation_distance = float(number(*e, "attenuationDistance", INFINITY));
                in.attenuation_color = vec3_or(*e, "attenuationColor", glm::vec3(1.0f));
            }
            if (const auto* e = extension(src.extensions, "KHR_materials_specular")) {
                in.specular_factor = float(number(*e, "specularFactor", 1.0));
                in.specular_color = vec3_or(*e, "specularColorFactor", glm::vec3(1.0f));
            }
            in.unlit = extension(src.extensions, "KHR_materials_unlit") != nullptr;
            if (in.ior == 0.0f) in.ior = 1.0f; // KHR_materials_ior: 0 is the "no refraction" special value
            m_out.materials.push_back(
                at_element(index_path("materials", i), [&] { return map_gltf_material(in, where, m_out.warnings); }));
            m_out.material_textures.push_back(m_textures.material(src, where));
            widen_nominal_for_textures(m_out.materials.back(), m_out.material_textures.back());
        }
        // The glTF default material, for primitives without one.
        GltfMaterialInput fallback;
        fallback.name = "glTF default";
        m_default_material = std::uint32_t(m_out.materials.size());
        m_out.materials.push_back(map_gltf_material(fallback, "default material", m_out.warnings));
        m_out.material_textures.emplace_back();
    }

    void visit(int index, const glm::mat4& parent, std::vector<bool>& on_path, int depth) {
        const std::string where = "node " + std::to_string(index);
        const std::string path = "nodes[" + std::to_string(index) + "]";
        if (index < 0 || std::size_t(index) >= m_model.nodes.size())
            fail(path, where + " out of range (" + std::to_string(m_model.nodes.size()) + " nodes)");
        if (on_path[std::size_t(index)]) fail(path, where + ": node hierarchy has a cycle");
        if (depth > kMaxNodeDepth) fail(path, where + ": node hierarchy deeper than " + std::to_string(kMaxNodeDepth));
        const tinygltf::Node& node = m_model.nodes[std::size_t(index)];
        const std::string named = where + (node.name.empty() ? "" : " '" + node.name + "'");
        const glm::mat4 world = parent * at_element(path, [&] { return local_transform(node, named); });

        if (node.mesh >= 0) {
            if (const auto* e = extension(node.extensions, "EXT_mesh_gpu_instancing")) {
                const std::vector<glm::mat4> instances = read_instance_transforms(m_model, *e, path);
                for (std::size_t i = 0; i < instances.size(); ++i)
                    add_mesh(node.mesh, world * instances[i], named + " instance " + std::to_string(i), path);
            } else {
                add_mesh(node.mesh, world, named, path);
            }
        } else if (node.mesh < -1) fail(path + ".mesh", named + ": mesh " + std::to_string(node.mesh) + " out of range");
        if (node.camera >= 0) add_camera(node.camera, world, named, path);
        if (const auto* e = extension(node.extensions, "KHR_lights_punctual")) add_light(*e, world, named, path);

        on_path[std::size_t(index)] = true;
        for (int child : node.children) visit(child, world, on_path, depth + 1);
        on_path[std::size_t(index)] = false;
    }

    // Where a node puts a mesh: its world transform (normals take the inverse
    // transpose; a mirroring one swaps the winding) and the node's names.
    struct Placement {
        glm::mat4 world;
        glm::mat3 normal_matrix;
        bool flip_winding;
        const std::string& node_where;
        const std::string& node_path;
    };

    // Every triangle primitive of mesh `mesh_index` becomes a TriangleMesh of its own.
    void add_mesh(int mesh_index, const glm::mat4& world, const std::string& node_where, const std::string& node_path) {
        if (std::size_t(mesh_index) >= m_model.meshes.size())
            fail(node_path + ".mesh", node_where + ": mesh " + std::to_string(mesh_index) + " out of range (" +
                             std::to_string(m_model.meshes.size()) + " meshes)");
        const tinygltf::Mesh& mesh = m_model.meshes[std::size_t(mesh_index)];
        const Placement place{world, glm::transpose(glm::inverse(glm::mat3(world))),
                              glm::determinant(glm::mat3(world)) < 0.0f, node_where, node_path};
        for (std::size_t p = 0; p < mesh.primitives.size(); ++p) {
            const std::string where = "mesh " + std::to_string(mesh_index) + " primitive " + std::to_string(p);
            const std::string path = index_path("meshes", std::size_t(mesh_index)) + ".primitives[" + std::to_string(p) + "]";
            add_primitive(mesh.primitives[p], where, path, place);
        }
    }

    // One primitive as one TriangleMesh: vertices placed in world space,
    // triangles wound and checked, then the surface attributes. Points,
    // lines and primitives without positions are skipped with a warning.
    void add_primitive(const tinygltf::Primitive& prim, const std::string& where, const std::string& path,
                       const Placement& place) {
        const std::optional<int> mode = triangle_mode(prim, where, path);
        if (!mode) return;
        const auto pos_it = prim.attributes.find("POSITION");
        if (pos_it == prim.attributes.end()) {
            m_out.warnings.push_back(where + ": no POSITION attribute; skipped");
            return;
        }
        const std::string position_ref = accessor_ref(path + ".attributes.POSITION", pos_it->second);
        const std::vector<glm::vec3> positions =
            at_element(position_ref, [&] { return read_vec3_accessor(m_model, pos_it->second, where); });
        const std::vector<glm::vec3> normals = read_normals(prim, positions.size(), where, path);
        const std::vector<std::uint32_t> tris = read_triangles(prim, *mode, positions.size(), where, path);
        if (prim.material >= int(m_out.materials.size()) - 1 || prim.material < -1)
            fail(path + ".material", where + ": material " + std::to_string(prim.material) + " out of range");

        TriangleMesh out;
        out.name = where + " (" + place.node_where + ")";
        out.material = prim.material >= 0 ? std::uint32_t(prim.material) : m_default_material;
        place_vertices(positions, normals, place, where, position_ref, out);
        const TriangleFixups fixups = add_triangles(tris, place.flip_winding, out);
        m_degenerate.add(where, fixups.dropped);
        m_turned.add(where, fixups.turned);
        if (out.indices.empty()) {
            if (fixups.dropped > 0) fail(path, where + ": every triangle is degenerate (zero area)");
            return;
        }
        read_surface_attributes(prim, place.world, place.flip_winding, positions.size(), where, path, out);
        out.positions.push_back(glm::vec3(0.0f)); // padding Embree may read
        m_out.meshes.push_back(std::move(out));
    }

    // The primitive's mode when it draws triangles; points and lines are
    // skipped with a warning, and an unknown mode fails.
    std::optional<int> triangle_mode(const tinygltf::Primitive& prim, const std::string& where, const std::string& path) {
        const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
        if (mode == TINYGLTF_MODE_TRIANGLES || mode == TINYGLTF_MODE_TRIANGLE_STRIP || mode == TINYGLTF_MODE_TRIANGLE_FAN)
            return mode;
        if (mode < 0 || mode > 6) fail(path + ".mode", where + ": invalid mode " + std::to_string(mode));
        m_out.warnings.push_back(where + ": points and lines are not rendered");
        return std::nullopt;
    }

    // NORMAL, one per vertex, or none.
    std::vector<glm::vec3> read_normals(const tinygltf::Primitive& prim, std::size_t vertices, const std::string& where,
                                        const std::string& path) const {
        const auto n_it = prim.attributes.find("NORMAL");
        if (n_it == prim.attributes.end()) return {};
        const std::string normal_ref = accessor_ref(path + ".attributes.NORMAL", n_it->second);
        std::vector<glm::vec3> normals =
            at_element(normal_ref, [&] { return read_vec3_accessor(m_model, n_it->second, where); });
        if (normals.size() != vertices)
            fail(normal_ref, where + ": NORMAL accessor " + std::to_string(n_it->second) + " has " +
                             std::to_string(normals.size()) + " elements, POSITION has " + std::to_string(vertices));
        return normals;
    }

    // The indices (or 0 .. vertices - 1 without an accessor), each checked
    // against the vertex count, as a triangle list.
    std::vector<std::uint32_t> read_triangles(const tinygltf::Primitive& prim, int mode, std::size_t vertices,
                                              const std::string& where, const std::string& path) const {
        std::vector<std::uint32_t> raw;
        const std::string indices_ref = accessor_ref(path + ".indices", prim.indices);
        if (prim.indices >= 0)
            raw = at_element(indices_ref, [&] { return read_index_accessor(m_model, prim.indices, where); });
        else {
            raw.resize(vertices);
            for (std::size_t i = 0; i < raw.size(); ++i) raw[i] = std::uint32_t(i);
        }
        for (std::size_t i = 0; i < raw.size(); ++i)
            if (raw[i] >= vertices)
                fail(indices_ref, where + ": accessor " + std::to_string(prim.indices) + " index " +
                                 std::to_string(i) + " = " + std::to_string(raw[i]) + " out of range (" +
                                 std::to_string(vertices) + " vertices)");
        return triangulate(raw, mode);
    }

    // Positions and normals to world space; a position the transform makes
    // non-finite or too large fails.
    static void place_vertices(const std::vector<glm::vec3>& positions, const std::vector<glm::vec3>& normals,
                               const Placement& place, const std::string& where, const std::string& position_ref,
                               TriangleMesh& out) {
        out.positions.reserve(positions.size() + 1);
        for (const glm::vec3& v : positions) {
            const glm::vec3 w = glm::vec3(place.world * glm::vec4(v, 1.0f));
            if (!std::isfinite(w.x) || !std::isfinite(w.y) || !std::isfinite(w.z) ||
                std::abs(w.x) > 1e18f || std::abs(w.y) > 1e18f || std::abs(w.z) > 1e18f)
                fail(place.node_path + " → " + position_ref, where + ": a transformed position is not finite or too large");
            out.positions.push_back(w);
        }
        if (!normals.empty()) {
            out.normals.reserve(normals.size());
            for (const glm::vec3& n : normals) {
                glm::vec3 w = place.normal_matrix * n;
                const float len = glm::length(w);
                out.normals.push_back(len > 1e-20f && std::isfinite(len) ? w / len : glm::vec3(0.0f));
            }
        }
    }

    struct TriangleFixups {
        std::size_t dropped = 0; // degenerate
        std::size_t turned = 0;  // wound against their normals
    };

    // The triangles of `tris` into out.indices, over out's world-space
    // vertices: wound counter-clockwise in world space, facing their normals,
    // degenerate ones dropped.
    static TriangleFixups add_triangles(const std::vector<std::uint32_t>& tris, bool flip_winding, TriangleMesh& out) {
        TriangleFixups fixups;
        for (std::size_t t = 0; t + 2 < tris.size(); t += 3) {
            std::uint32_t a = tris[t], b = tris[t + 1], c = tris[t + 2];
            if (flip_winding) std::swap(b, c);
            const glm::vec3 ng = glm::cross(out.positions[b] - out.positions[a], out.positions[c] - out.positions[a]);
            // Drop degenerate triangles: they have no normal and would only add NaNs.
            // The passes normalise ng with denormals flushed to zero: a squared length
            // below FLT_MIN (a sliver ~1e-19 m wide) would give them a NaN normal.
            const float len2 = glm::dot(ng, ng);
            if (!(len2 >= std::numeric_limits<float>::min()) || !std::isfinite(len2)) {
                ++fixups.dropped;
                continue;
            }
            // A triangle wound against all its NORMALs (an inside-out sphere from a
            // generator) is turned to face the way they do: otherwise make_surface
            // finds every shading normal on the far side, shades it flat (faceted
            // highlights) and takes its outside for the back. The normals are the
            // explicit statement of which side is out; pbrt and Mitsuba orient by them too.
            // Slivers (a pole's zero-width triangles) are left: their ng is rounding noise.
            const float e2 = std::max({glm::dot(out.positions[b] - out.positions[a], out.positions[b] - out.positions[a]),
                                       glm::dot(out.positions[c] - out.positions[a], out.positions[c] - out.positions[a]),
                                       glm::dot(out.positions[c] - out.positions[b], out.positions[c] - out.positions[b])});
            if (!out.normals.empty() && len2 > 1e-8f * e2 * e2 &&
                glm::dot(ng, out.normals[a] + out.normals[b] + out.normals[c]) < 0.0f) {
                std::swap(b, c);
                ++fixups.turned;
            }
            out.indices.insert(out.indices.end(), {a, b, c});
        }
        return fixups;
    }

    // TEXCOORD_0/1, COLOR_0 and TANGENT (or generated tangents when a normal
    // texture needs them); each must have one element per vertex.
    void read_surface_attributes(const tinygltf::Primitive& prim, const glm::mat4& world, bool flip_winding,
                                 std::size_t vertices, const std::string& where, const std::string& path,
                                 TriangleMesh& out) {
        auto attribute = [&](const char* name, std::initializer_list<int> widths, int& width) -> std::vector<float> {
            const auto it = prim.attributes.find(name);
            if (it == prim.attributes.end()) return {};
            std::vector<float> v =
                at_element(accessor_ref(path + ".attributes." + name, it->second),
                           [&] { return read_attribute_accessor(m_model, it->second, width, where + " " + name); });
            if (std::find(widths.begin(), widths.end(), width) == widths.end() ||
                v.size() != vertices * std::size_t(width)) {
                m_out.warnings.push_back(where + ": " + name + " accessor " + std::to_string(it->second) +
                                         " has the wrong type or count; ignored");
                return {};
            }
            return v;
        };
        int w = 0;
        for (int set = 0; set < 2; ++set) {
            const std::vector<float> uv = attribute(set == 0 ? "TEXCOORD_0" : "TEXCOORD_1", {2}, w);
            auto& dst = set == 0 ? out.uv0 : out.uv1;
            for (std::size_t i = 0; i + 1 < uv.size(); i += 2) dst.emplace_back(uv[i], uv[i + 1]);
        }
        if (const std::vector<float> c = attribute("COLOR_0", {3, 4}, w); !c.empty()) {
            for (std::size_t i = 0; i < vertices; ++i)
                out.colors.emplace_back(c[i * w], c[i * w + 1], c[i * w + 2], w == 4 ? c[i * w + 3] : 1.0f);
        }
        const bool wants_tangents = m_out.material_textures[out.material].normal.valid();
        if (const std::vector<float> t = attribute("TANGENT", {4}, w); !t.empty() && wants_tangents) {
            const glm::mat3 m(world);
            for (std::size_t i = 0; i < vertices; ++i) {
                const glm::vec3 v = m * glm::vec3(t[4 * i], t[4 * i + 1], t[4 * i + 2]);
                const float len = glm::length(v);
                // A mirroring transform flips cross(n, t): the sign keeps the bitangent.
                const float sign = (t[4 * i + 3] < 0.0f ? -1.0f : 1.0f) * (flip_winding ? -1.0f : 1.0f);
                out.tangents.emplace_back(len > 1e-20f ? v / len : glm::vec3(0.0f), sign);
            }
        }
        if (wants_tangents && out.tangents.empty()) {
            const int set = m_out.material_textures[out.material].normal.texcoord;
            const auto& uv = set == 0 ? out.uv0 : out.uv1;
            if (!uv.empty()) {
                GeneratedTangents g = generate_tangents(out.positions, out.normals, uv, out.indices);
                append_copies(out, g.copies);
                out.tangents = std::move(g.tangents);
            } else m_out.warnings.push_back(where + ": normalTexture without TEXCOORD_" + std::to_string(set) + "; ignored");
        }
    }

    // The vertices a tangent split appended (gltf_tangents.hpp): every other attribute copied.
    static void append_copies(TriangleMesh& out, const std::vector<std::uint32_t>& copies) {
        auto copy = [&](auto& v) {
            if (v.empty()) return;
            for (const std::uint32_t i : copies) {
                const auto value = v[i]; // by value: push_back may reallocate
                v.push_back(value);
            }
        };
        copy(out.positions);
        copy(out.normals);
        copy(out.uv0);
        copy(out.uv1);
        copy(out.colors);
    }

    static std::vector<std::uint32_t> triangulate(const std::vector<std::uint32_t>& idx, int mode) {
        std::vector<std::uint32_t> out;
        if (mode == TINYGLTF_MODE_TRIANGLES) {
            out.assign(idx.begin(), idx.begin() + std::ptrdiff_t(idx.size() / 3 * 3));
        } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
            for (std::size_t i = 2; i < idx.size(); ++i) {
                if (i % 2 == 0) out.insert(out.end(), {idx[i - 2], idx[i - 1], idx[i]});
                else out.insert(out.end(), {idx[i - 1], idx[i - 2], idx[i]});
            }
        } else {
            for (std::size_t i = 2; i < idx.size(); ++i) out.insert(out.end(), {idx[0], idx[i - 1], idx[i]});
        }
        return out;
    }

    void add_camera(int index, const glm::mat4& world, const std::string& where, const std::string& node_path) {
        const std::string path = index_path("cameras", std::size_t(index));
        if (std::size_t(index) >= m_model.cameras.size())
            fail(node_path + ".camera", where + ": camera " + std::to_string(index) + " out of range (" +
                             std::to_string(m_model.cameras.size()) + " cameras)");
        const tinygltf::Camera& cam = m_model.cameras[std::size_t(index)];
        const bool ortho = cam.type == "orthographic";
        if (!ortho && cam.type != "perspective") {
            m_out.warnings.push_back(where + ": camera " + std::to_string(index) + " is of unknown type '" +
                                     cam.type + "'; ignored");
            return;
        }
        const float ymag = ortho ? float(std::abs(cam.orthographic.ymag)) : 0.0f;
        if (ortho && !(ymag > 0.0f && std::isfinite(ymag)))
            fail(path + ".orthographic.ymag", where + ": camera " + std::to_string(index) + " orthographic ymag " +
                             std::to_string(ymag) + " must be positive");
        // look_at wants a field of view; an orthographic camera keeps the default one unused.
        const float yfov = ortho ? 0.8f : float(cam.perspective.yfov);
        if (!(yfov > 0.0f && yfov < 3.14159f))
            fail(path + ".perspective.yfov", where + ": camera " + std::to_string(index) + " yfov " + std::to_string(yfov) +
                             " outside (0, pi)");
        const glm::vec3 eye(world * glm::vec4(0, 0, 0, 1));
        const glm::vec3 fwd(world * glm::vec4(0, 0, -1, 0));
        const glm::vec3 up(world * glm::vec4(0, 1, 0, 0));
        try {
            Camera c = Camera::look_at(eye, eye + fwd, up, yfov);
            c.ymag = ymag;
            c.name = cam.name;
            m_out.cameras.push_back(c);
        } catch (const Error& e) {
            fail(node_path + " → " + path, where + ": camera " + std::to_string(index) + ": " + e.what());
        }
    }

    void add_light(const tinygltf::Value& ext, const glm::mat4& world, const std::string& where,
                   const std::string& node_path) {
        const int index = int(number(ext, "light", -1));
        if (index < 0 || std::size_t(index) >= m_model.lights.size())
            fail(node_path + ".extensions.KHR_lights_punctual.light", where + ": KHR_lights_punctual light " + std::to_string(index) + " out of range (" +
                             std::to_string(m_model.lights.size()) + " lights)");
        const tinygltf::Light& src = m_model.lights[std::size_t(index)];
        const std::string lw = where + ": light " + std::to_string(index);
        const std::string path = "extensions.KHR_lights_punctual.lights[" + std::to_string(index) + "]";
        Light light;
        light.name = src.name.empty() ? "light " + std::to_string(index) : src.name;
        glm::vec3 color(1.0f);
        if (src.color.size() >= 3) color = {float(src.color[0]), float(src.color[1]), float(src.color[2])};
        const float intensity = float(src.intensity);
        if (!std::isfinite(intensity) || intensity < 0.0f || !std::isfinite(color.x + color.y + color.z) ||
            color.x < 0.0f || color.y < 0.0f || color.z < 0.0f)
            fail(path, lw + ": colour and intensity must be finite and non-negative");
        // Past this, photon powers and pixel sums overflow to +Inf (a float
        // holds 3.4e38): refused rather than clamped, as a typo's exponent.
        constexpr float kMaxIntensity = 1e15f;
        const float peak = intensity * std::max({color.x, color.y, color.z, 1.0f});
        if (!(peak <= kMaxIntensity))
            fail(path + ".intensity", lw + " (" + path + ".intensity): intensity " + std::to_string(double(intensity)) +
                                          " (times the colour) is more than 1e15; its light would overflow");
        light.intensity = color * intensity;
        light.position = glm::vec3(world * glm::vec4(0, 0, 0, 1));
        const glm::vec3 dir(world * glm::vec4(0, 0, -1, 0));
        if (glm::length(dir) > 0.0f) light.direction = glm::normalize(dir);
        if (src.type == "point") light.type = LightType::point;
        else if (src.type == "directional") light.type = LightType::directional;
        else if (src.type == "spot") {
            light.type = LightType::spot;
            const double inner = src.spot.innerConeAngle, outer = src.spot.outerConeAngle;
            if (!(inner >= 0.0 && outer > 0.0 && inner < outer && outer <= 1.5707964))
                fail(path + ".spot", lw + ": spot cone angles must satisfy 0 <= inner < outer <= pi/2");
            light.cos_inner = float(std::cos(inner));
            light.cos_outer = float(std::cos(outer));
        } else fail(path + ".type", lw + ": unknown light type '" + src.type + "'");
        if (src.range > 0.0) m_out.warnings.push_back(lw + ": range is ignored (physical inverse-square falloff)");
        if (light.intensity == glm::vec3(0.0f)) {
            m_out.warnings.push_back(lw + ": zero intensity; ignored");
            return;
        }
        m_out.lights.push_back(light);
    }

    const tinygltf::Model& m_model;
    SceneData& m_out;
    GltfTextures m_textures;
    std::uint32_t m_default_material = 0;
    FixupTally m_degenerate, m_turned;
};

} // namespace

std::unique_ptr<SceneData> load_gltf(ParsedGltf parsed, const LoadOptions& options,
                                     const std::filesystem::path& base_dir) {
    const std::string& source = options.source_name;
    // Validate (throws SceneError) and resolve every buffer; the model is
    // filled from the same parsed document (gltf_model.hpp: tinygltf does not parse it again).
    PreparedGltf prepared = prepare_gltf(
        std::move(parsed),
        {source, base_dir, options.allow_external_files, {kSupportedExtensions.begin(), kSupportedExtensions.end()}});
    tinygltf::Model model;
    fill_model(prepared.document, std::move(prepared.buffers), model);
    prepared.document = nullptr; // the builder reads the model

    auto data = std::make_unique<SceneData>();
    data->source = source;
    data->warnings = std::move(prepared.warnings);
    try {
        Builder(model, prepared, *data, options.max_texture_bytes).run();
    } catch (const TextureBudgetError& e) {
        throw TextureBudgetError(source + ": " + e.what(), ErrorLocation{source, e.where().element});
    } catch (const SceneError& e) {
        throw SceneError(source + ": " + e.what(), ErrorLocation{source, e.where().element});
    }
    return data;
}

std::unique_ptr<SceneData> load_gltf(std::span<const unsigned char> bytes, const LoadOptions& options,
                                     const std::filesystem::path& base_dir) {
    return load_gltf(parse_gltf(bytes, options.source_name, options.json), options, base_dir);
}

} // namespace pm::detail
