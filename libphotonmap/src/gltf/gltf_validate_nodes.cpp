// Nodes (transforms, references, node-level extensions), the node hierarchy
// (one parent per node, no loops), scenes and skins.
#include "gltf_validation_context.hpp"
#include "gltf_instanced_triangles.hpp"

#include <algorithm>
#include <cmath>
#include <set>

namespace pm::detail::gltf {

namespace {

// The builder copies every instance of a mesh; past this many triangles (or
// vertices) in the rendered scene the input is refused instead.
constexpr std::int64_t kMaxSceneTriangles = std::int64_t(1) << 25;

// A matrix is decomposable into T * R * S when its last row is (0 0 0 1) and
// its upper 3x3 columns are orthogonal (a reflection counts as negative scale).
bool decomposable(const std::vector<double>& m) {
    constexpr double eps = 1e-5;
    if (std::abs(m[3]) > eps || std::abs(m[7]) > eps || std::abs(m[11]) > eps || std::abs(m[15] - 1.0) > eps)
        return false;
    double col[3][3];
    for (int c = 0; c < 3; ++c) {
        double len = 0.0;
        for (int r = 0; r < 3; ++r) len += m[std::size_t(4 * c + r)] * m[std::size_t(4 * c + r)];
        len = std::sqrt(len);
        for (int r = 0; r < 3; ++r) col[c][r] = len > 0.0 ? m[std::size_t(4 * c + r)] / len : 0.0;
    }
    for (int a = 0; a < 3; ++a)
        for (int b = a + 1; b < 3; ++b) {
            const double dot = col[a][0] * col[b][0] + col[a][1] * col[b][1] + col[a][2] * col[b][2];
            if (std::abs(dot) > 1e-3) return false;
        }
    return true;
}

struct NodeInfo {
    std::int64_t mesh = -1, skin = -1;
    bool has_matrix = false;
    std::vector<std::int64_t> children;
};

void check_node_extensions(Context& ctx, const ObjectReader& n) {
    const Json* ext = n.find("extensions");
    if (!ext || !ext->is_object()) return;
    const std::string ep = n.at("extensions");
    if (const auto l = ext->find("KHR_lights_punctual"); l != ext->end() && l->is_object() && ctx.uses(l.key())) {
        ObjectReader r(ctx, *l, child_path(ep, "KHR_lights_punctual"));
        r.known_members({"light"});
        const auto root_ext = ctx.root->find("extensions");
        const bool defined =
            root_ext != ctx.root->end() && root_ext->is_object() && root_ext->contains("KHR_lights_punctual");
        if (!r.has("light")) r.require("light");
        if (!defined) ctx.report.error(r.path(), "requires extensions.KHR_lights_punctual to be defined");
        else r.index("light", "KHR_lights_punctual.lights", false);
    }
    if (const auto v = ext->find("KHR_node_visibility"); v != ext->end() && v->is_object() && ctx.uses(v.key())) {
        ObjectReader r(ctx, *v, child_path(ep, "KHR_node_visibility"));
        r.known_members({"visible"});
        r.boolean("visible");
    }
    if (const auto g = ext->find("EXT_mesh_gpu_instancing"); g != ext->end() && g->is_object() && ctx.uses(g.key())) {
        ObjectReader r(ctx, *g, child_path(ep, "EXT_mesh_gpu_instancing"));
        r.known_members({"attributes"});
        if (const Json* attrs = r.object("attributes", true)) {
            ObjectReader a(ctx, *attrs, r.at("attributes"));
            for (auto it = attrs->begin(); it != attrs->end(); ++it) a.index(it.key(), "accessors", false);
        }
    }
}

NodeInfo check_node(Context& ctx, const Json& obj, const std::string& path, std::vector<std::size_t>* child_at) {
    ObjectReader n(ctx, obj, path);
    n.known_members({"camera", "children", "skin", "matrix", "mesh", "rotation", "scale", "translation", "weights",
                     "name"});
    n.extensions(Kind::node);
    n.string("name", false);
    NodeInfo info;
    n.index("camera", "cameras", false);
    info.mesh = n.index("mesh", "meshes", false).value_or(-1);
    info.skin = n.index("skin", "skins", false).value_or(-1);
    if (const auto children = n.indices("children", "nodes", false, child_at)) info.children = *children;

    const auto matrix = n.numbers("matrix", false, {16});
    const auto rotation = n.numbers("rotation", false, {4}, {-1.0, 1.0, false, false});
    n.numbers("scale", false, {3});
    n.numbers("translation", false, {3});
    info.has_matrix = n.has("matrix");
    if (info.has_matrix && (n.has("rotation") || n.has("scale") || n.has("translation")))
        ctx.report.error(n.at("matrix"), "a node can have either a matrix or translation/rotation/scale, not both");
    else if (matrix && !decomposable(*matrix))
        ctx.report.error(n.at("matrix"), "matrix must be decomposable into translation, rotation and scale");
    if (rotation) {
        const auto& q = *rotation;
        const double len = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
        if (std::abs(len - 1.0) > 1e-5)
            ctx.report.error(n.at("rotation"), "rotation quaternion must be unit length (length " +
                                                   format_number(len) + ")");
    }
    const auto weights = n.numbers("weights", false, {});
    if (n.has("skin") && !n.has("mesh")) ctx.report.error(n.at("skin"), "skin requires 'mesh' to be defined");
    if (n.has("weights") && !n.has("mesh")) ctx.report.error(n.at("weights"), "weights requires 'mesh' to be defined");
    if (info.mesh >= 0) {
        const std::int64_t targets = ctx.mesh_targets[std::size_t(info.mesh)];
        if (weights && targets >= 0 && std::int64_t(weights->size()) != targets)
            ctx.report.error(n.at("weights"), "weights has " + std::to_string(weights->size()) +
                                                  " elements, but mesh " + std::to_string(info.mesh) + " has " +
                                                  std::to_string(targets) + " morph targets");
        const bool skinned = ctx.mesh_skinned[std::size_t(info.mesh)] != 0;
        if (n.has("skin") && !skinned)
            ctx.report.error(path, "node has a skin, but mesh " + std::to_string(info.mesh) + " has no joints data");
        if (!n.has("skin") && skinned) ctx.report.warning(path, "node uses a skinned mesh but has no skin");
    }
    check_node_extensions(ctx, n);
    return info;
}

// Tarjan's strongly connected components, iteratively (hierarchies can be deep).
std::vector<char> nodes_on_cycles(const std::vector<NodeInfo>& nodes) {
    const std::size_t n = nodes.size();
    std::vector<std::int64_t> index(n, -1), low(n, 0);
    std::vector<char> on_stack(n, 0), out(n, 0);
    std::vector<std::size_t> stack;
    struct Frame {
        std::size_t v, next_child;
    };
    std::vector<Frame> calls;
    std::int64_t counter = 0;
    auto open = [&](std::size_t v) {
        index[v] = low[v] = counter++;
        stack.push_back(v);
        on_stack[v] = 1;
        calls.push_back({v, 0});
    };
    for (std::size_t start = 0; start < n; ++start) {
        if (index[start] >= 0) continue;
        open(start);
        while (!calls.empty()) {
            const std::size_t v = calls.back().v;
            const std::vector<std::int64_t>& children = nodes[v].children;
            if (calls.back().next_child < children.size()) {
                const auto w = std::size_t(children[calls.back().next_child++]);
                if (w == v) out[v] = 1;
                if (index[w] < 0) open(w);
                else if (on_stack[w]) low[v] = std::min(low[v], index[w]);
                continue;
            }
            calls.pop_back();
            if (!calls.empty()) low[calls.back().v] = std::min(low[calls.back().v], low[v]);
            if (low[v] != index[v]) continue;
            std::vector<std::size_t> component;
            std::size_t w;
            do {
                w = stack.back();
                stack.pop_back();
                on_stack[w] = 0;
                component.push_back(w);
            } while (w != v);
            if (component.size() > 1)
                for (std::size_t c : component) out[c] = 1;
        }
    }
    return out;
}

// The forest of first-parent edges, for O(1) ancestor tests: nodes in or
// below a loop belong to no tree.
struct Forest {
    std::vector<std::int64_t> root;         // topmost ancestor, -1 when none
    std::vector<std::int64_t> enter, leave; // DFS interval
    bool ancestor_or_self(std::int64_t a, std::int64_t n) const {
        return root[std::size_t(a)] >= 0 && root[std::size_t(a)] == root[std::size_t(n)] &&
               enter[std::size_t(a)] <= enter[std::size_t(n)] && leave[std::size_t(n)] <= leave[std::size_t(a)];
    }
};

Forest make_forest(const std::vector<NodeInfo>& nodes, const std::vector<std::int64_t>& parent) {
    const std::size_t n = nodes.size();
    Forest f{std::vector<std::int64_t>(n, -1), std::vector<std::int64_t>(n, 0), std::vector<std::int64_t>(n, 0)};
    std::int64_t clock = 0;
    std::vector<std::pair<std::size_t, std::size_t>> stack; // (node, next child)
    for (std::size_t r = 0; r < n; ++r) {
        if (parent[r] >= 0) continue;
        stack.push_back({r, 0});
        f.root[r] = std::int64_t(r);
        f.enter[r] = clock++;
        while (!stack.empty()) {
            auto& [v, next] = stack.back();
            if (next < nodes[v].children.size()) {
                const auto c = std::size_t(nodes[v].children[next++]);
                if (parent[c] != std::int64_t(v) || f.root[c] >= 0) continue; // not its tree edge
                f.root[c] = std::int64_t(r);
                f.enter[c] = clock++;
                stack.push_back({c, 0});
                continue;
            }
            f.leave[v] = clock++;
            stack.pop_back();
        }
    }
    return f;
}

// a + b and a x b for non-negative sizes, stopping at 2^62.
std::int64_t add_capped(std::int64_t a, std::int64_t b) {
    constexpr std::int64_t cap = std::int64_t(1) << 62;
    return a >= cap - std::min(b, cap) ? cap : a + b;
}
std::int64_t mul_capped(std::int64_t a, std::int64_t b) {
    constexpr std::int64_t cap = std::int64_t(1) << 62;
    return b > 0 && a > cap / b ? cap : a * b;
}

// Upper bounds of what the scene builder makes of a mesh, per instance.
struct MeshSize {
    std::int64_t triangles = 0, vertices = 0;
};

std::vector<MeshSize> mesh_sizes(const Context& ctx) {
    std::vector<MeshSize> out(ctx.size("meshes"));
    auto zeros = [&](std::int64_t a) {
        return a >= 0 && ctx.accessors[std::size_t(a)].buffer_view < 0 && !ctx.accessors[std::size_t(a)].sparse;
    };
    for (const PrimitiveInfo& p : ctx.primitives) {
        if (p.position < 0 || zeros(p.position) ||
            (p.indices >= 0 && ctx.accessors[std::size_t(p.indices)].buffer_view < 0))
            continue; // not rendered (see make_parser_input)
        std::int64_t count = std::max<std::int64_t>(p.vertex_count, 0);
        if (p.indices >= 0 && ctx.accessors[std::size_t(p.indices)].defined)
            count = ctx.accessors[std::size_t(p.indices)].count;
        MeshSize& m = out[p.mesh];
        if (p.mode == 4) m.triangles = add_capped(m.triangles, count / 3);
        else if (p.mode == 5 || p.mode == 6) m.triangles = add_capped(m.triangles, std::max<std::int64_t>(count - 2, 0));
        m.vertices = add_capped(m.vertices, std::max<std::int64_t>(p.vertex_count, 0));
    }
    return out;
}

} // namespace

void check_nodes_and_scenes(Context& ctx) {
    const std::size_t count = ctx.size("nodes");
    std::vector<NodeInfo> nodes(count);
    std::vector<std::vector<std::size_t>> child_at(count); // position of each child in "children"
    for (std::size_t i = 0; i < count; ++i)
        if (const Json* o = ctx.item("nodes", i)) nodes[i] = check_node(ctx, *o, child_path("nodes", i), &child_at[i]);

    // One parent per node.
    std::vector<std::int64_t>& parent = ctx.node_parent;
    parent.assign(count, -1);
    for (std::size_t p = 0; p < count; ++p)
        for (std::size_t k = 0; k < nodes[p].children.size(); ++k) {
            const std::int64_t c = nodes[p].children[k];
            if (parent[std::size_t(c)] >= 0) {
                ctx.report.error(child_path(child_path(child_path("nodes", p), "children"), child_at[p][k]),
                                 "node " + std::to_string(c) + " already has parent node " +
                                     std::to_string(parent[std::size_t(c)]));
                continue;
            }
            parent[std::size_t(c)] = std::int64_t(p);
        }

    // Loops: nodes on a cycle of the children graph (any parent, not only the
    // first) are those in a strongly connected component with an edge inside.
    const std::vector<char> in_loop = nodes_on_cycles(nodes);
    for (std::size_t i = 0; i < count; ++i)
        if (in_loop[i]) ctx.report.error(child_path("nodes", i), "node is part of a loop in the node hierarchy");
    const Forest forest = make_forest(nodes, parent);

    // Skinned nodes, by the tree they are in, with the trees of their joints.
    std::vector<std::vector<std::size_t>> skinned_in_tree(count);
    std::vector<std::vector<std::int64_t>> joint_trees(count);
    for (std::size_t n = 0; n < count; ++n) {
        if (nodes[n].skin < 0 || nodes[n].mesh < 0 || forest.root[n] < 0) continue;
        const Json* skin = ctx.item("skins", std::size_t(nodes[n].skin));
        const auto joints = skin ? skin->find("joints") : Json::const_iterator();
        if (!skin || joints == skin->end() || !joints->is_array()) continue;
        std::set<std::int64_t> trees;
        for (const Json& j : *joints)
            if (is_integer(j) && as_integer(j) >= 0 && std::size_t(as_integer(j)) < count)
                trees.insert(forest.root[std::size_t(as_integer(j))]);
        joint_trees[n].assign(trees.begin(), trees.end());
        skinned_in_tree[std::size_t(forest.root[n])].push_back(n);
    }

    // Scenes: unique root nodes; skinned nodes need their joints in the scene.
    std::size_t skin_work = 0;
    constexpr std::size_t kMaxSkinWork = std::size_t(1) << 24; // past this the (rare) rule is not checked
    for (std::size_t s = 0; s < ctx.size("scenes"); ++s) {
        const Json* obj = ctx.item("scenes", s);
        if (!obj) continue;
        const std::string sp = child_path("scenes", s);
        ObjectReader r(ctx, *obj, sp);
        r.known_members({"nodes", "name"});
        r.extensions(Kind::scene);
        r.string("name", false);
        std::vector<std::size_t> at;
        const auto roots = r.indices("nodes", "nodes", false, &at);
        if (!roots) continue;
        for (std::size_t k = 0; k < roots->size(); ++k) {
            const auto root = std::size_t((*roots)[k]);
            if (parent[root] >= 0 || in_loop[root])
                ctx.report.error(child_path(r.at("nodes"), at[k]), "node " + std::to_string(root) + " is not a root node");
        }
        const std::set<std::int64_t> trees(roots->begin(), roots->end());
        for (std::int64_t root : *roots) {
            for (std::size_t n : skinned_in_tree[std::size_t(root)]) {
                if ((skin_work += joint_trees[n].size() + 1) > kMaxSkinWork) break;
                for (std::int64_t t : joint_trees[n])
                    if (t < 0 || !trees.count(t)) {
                        ctx.report.error(child_path("nodes", n), "node with a skinned mesh is used in scene " +
                                                                     std::to_string(s) + ", which does not contain "
                                                                     "all joints of its skin");
                        break;
                    }
            }
        }
    }

    // What the builder will instance: the default scene's trees (or every
    // root when there are no scenes) must stay within memory limits.
    std::vector<std::int64_t> roots;
    std::string where = "nodes";
    const std::size_t scenes = ctx.size("scenes");
    if (scenes > 0) {
        std::size_t s = 0;
        if (const auto it = ctx.root->find("scene"); it != ctx.root->end() && is_integer(*it) && as_integer(*it) >= 0 &&
                                                    std::size_t(as_integer(*it)) < scenes)
            s = std::size_t(as_integer(*it));
        where = child_path("scenes", s);
        if (const Json* scene = ctx.item("scenes", s))
            if (const auto ns = scene->find("nodes"); ns != scene->end() && ns->is_array())
                for (const Json& v : *ns)
                    if (is_integer(v) && as_integer(v) >= 0 && std::size_t(as_integer(v)) < count)
                        roots.push_back(as_integer(v));
    } else {
        for (std::size_t n = 0; n < count; ++n)
            if (parent[n] < 0) roots.push_back(std::int64_t(n));
    }
    const std::vector<MeshSize> sizes = mesh_sizes(ctx);
    MeshSize total;
    std::vector<char> seen(count, 0);
    std::vector<std::int64_t> stack(roots.begin(), roots.end());
    while (!stack.empty()) {
        const auto n = std::size_t(stack.back());
        stack.pop_back();
        if (seen[n]) continue;
        seen[n] = 1;
        if (nodes[n].mesh >= 0) {
            // EXT_mesh_gpu_instancing: the builder copies the mesh per instance.
            const Json* node = ctx.item("nodes", n);
            const std::int64_t copies =
                node ? std::int64_t(std::min<std::uint64_t>(mesh_instances(*ctx.root, *node), std::uint64_t(1) << 62)) : 1;
            const MeshSize& m = sizes[std::size_t(nodes[n].mesh)];
            total.triangles = add_capped(total.triangles, mul_capped(m.triangles, copies));
            total.vertices = add_capped(total.vertices, mul_capped(m.vertices, copies));
        }
        for (std::int64_t c : nodes[n].children) stack.push_back(c);
    }
    if (total.triangles > kMaxSceneTriangles || total.vertices > kMaxSceneTriangles)
        ctx.report.error(where, "the scene instances up to " + std::to_string(total.triangles) + " triangles and " +
                                    std::to_string(total.vertices) + " vertices, more than the " +
                                    std::to_string(kMaxSceneTriangles) + " this loader accepts");
}

void check_skins(Context& ctx) {
    const std::size_t count = ctx.size("nodes");
    std::vector<NodeInfo> nodes(count);
    for (std::size_t i = 0; i < count; ++i)
        if (const Json* o = ctx.item("nodes", i)) {
            const auto ch = o->find("children");
            if (ch == o->end() || !ch->is_array()) continue;
            for (const Json& c : *ch)
                if (is_integer(c) && as_integer(c) >= 0 && std::size_t(as_integer(c)) < count)
                    nodes[i].children.push_back(as_integer(c));
        }
    const Forest forest = make_forest(nodes, ctx.node_parent);
    for (std::size_t s = 0; s < ctx.size("skins"); ++s) {
        const Json* obj = ctx.item("skins", s);
        if (!obj) continue;
        const std::string sp = child_path("skins", s);
        ObjectReader r(ctx, *obj, sp);
        r.known_members({"inverseBindMatrices", "skeleton", "joints", "name"});
        r.extensions(Kind::skin);
        r.string("name", false);
        const auto skeleton = r.index("skeleton", "nodes", false);
        const auto joints = r.indices("joints", "nodes", true);
        if (const auto ibm = r.index("inverseBindMatrices", "accessors", false)) {
            const AccessorInfo& a = ctx.accessors[std::size_t(*ibm)];
            const std::string ip = r.at("inverseBindMatrices");
            if (a.defined) {
                if (a.type != "MAT4" || a.component_type != kFloat || a.normalized)
                    ctx.report.error(ip, "invalid inverse bind matrices accessor format " + a.format() +
                                             "; must be {MAT4, FLOAT}");
                const Json* jarr = r.find("joints");
                if (jarr && jarr->is_array() && a.count < std::int64_t(jarr->size()))
                    ctx.report.error(ip, "inverse bind matrices accessor has " + std::to_string(a.count) +
                                             " elements, fewer than the " + std::to_string(jarr->size()) + " joints");
                if (a.buffer_view >= 0) {
                    ctx.use_view(a.buffer_view, ViewUsage::other, ip);
                    if (ctx.views[std::size_t(a.buffer_view)].byte_stride != 0)
                        ctx.report.error(ip, "bufferView of inverse bind matrices must not define byteStride");
                }
                ctx.data_checks.push_back({DataRule::inverse_bind_matrix, *ibm, ip, 0, false});
            }
        }
        if (!joints) continue;
        const Json& jarr = *r.find("joints");
        bool common = joints->size() == jarr.size() && !joints->empty();
        for (std::int64_t j : *joints)
            if (forest.root[std::size_t(j)] < 0 || forest.root[std::size_t(j)] != forest.root[std::size_t(joints->front())])
                common = false;
        if (!common) {
            ctx.report.error(r.at("joints"), "joints do not have a common root");
        } else if (skeleton) {
            for (std::int64_t j : *joints)
                if (!forest.ancestor_or_self(*skeleton, j)) {
                    ctx.report.error(r.at("skeleton"), "skeleton node " + std::to_string(*skeleton) +
                                                           " is not a common root of the joints");
                    break;
                }
        }
    }
}

} // namespace pm::detail::gltf
