#include "gltf_instanced_triangles.hpp"

#include "gltf_json_member.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <vector>

namespace pm::detail {

namespace {

using Json = nlohmann::json;

const Json* member(const Json& obj, const char* key) { return json_member(obj, key); }

std::uint64_t count_of(const Json* accessors, const Json* index) {
    if (!accessors || !accessors->is_array() || !index || !index->is_number_unsigned() ||
        index->get<std::uint64_t>() >= accessors->size())
        return 0;
    const Json* c = member((*accessors)[index->get<std::size_t>()], "count");
    return c && c->is_number_unsigned() ? c->get<std::uint64_t>() : 0;
}

std::uint64_t mesh_triangles(const Json* accessors, const Json& mesh) {
    const Json* primitives = member(mesh, "primitives");
    if (!primitives || !primitives->is_array()) return 0;
    std::uint64_t total = 0;
    for (const Json& p : *primitives) {
        if (!p.is_object()) continue;
        const Json* m = member(p, "mode");
        const int mode = m && m->is_number_integer() ? m->get<int>() : 4;
        std::uint64_t n = 0;
        if (const Json* indices = member(p, "indices")) n = count_of(accessors, indices);
        else if (const Json* attributes = member(p, "attributes"))
            n = count_of(accessors, member(*attributes, "POSITION"));
        if (mode == 4) total += n / 3;
        else if ((mode == 5 || mode == 6) && n >= 3) total += n - 2;
    }
    return total;
}

} // namespace

std::uint64_t mesh_instances(const Json& doc, const Json& node) {
    const Json* ext = member(node, "extensions");
    const Json* inst = ext ? member(*ext, "EXT_mesh_gpu_instancing") : nullptr;
    const Json* attributes = inst ? member(*inst, "attributes") : nullptr;
    if (!attributes || !attributes->is_object()) return 1;
    const Json* accessors = member(doc, "accessors");
    std::uint64_t n = 0;
    for (const char* name : {"TRANSLATION", "ROTATION", "SCALE"}) n = std::max(n, count_of(accessors, member(*attributes, name)));
    return n;
}

std::uint64_t instanced_triangles(const Json& doc) {
    const Json* accessors = member(doc, "accessors");
    const Json* meshes = member(doc, "meshes");
    const Json* nodes = member(doc, "nodes");
    if (!meshes || !meshes->is_array() || !nodes || !nodes->is_array()) return 0;
    std::vector<std::uint64_t> per_mesh(meshes->size());
    for (std::size_t m = 0; m < meshes->size(); ++m) per_mesh[m] = mesh_triangles(accessors, (*meshes)[m]);
    std::uint64_t total = 0;
    for (const Json& n : *nodes) {
        const Json* mesh = member(n, "mesh");
        if (!mesh || !mesh->is_number_unsigned()) continue;
        constexpr std::uint64_t cap = std::uint64_t(1) << 62;
        if (const std::uint64_t m = mesh->get<std::uint64_t>(); m < per_mesh.size()) {
            const std::uint64_t copies = mesh_instances(doc, n);
            total += copies == 0 || per_mesh[m] <= cap / copies ? per_mesh[m] * copies : cap;
        }
        if (total > cap) break;
    }
    return total;
}

} // namespace pm::detail
