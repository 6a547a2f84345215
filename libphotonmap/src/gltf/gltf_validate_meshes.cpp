// Meshes and their primitives: attribute semantics and accessor formats,
// morph targets, and what the primitive's material expects of it.
#include "gltf_validation_context.hpp"

#include <algorithm>
#include <functional>
#include <map>

namespace pm::detail::gltf {

namespace {

struct Semantic {
    bool valid = false;
    std::string base; // POSITION, TEXCOORD, ... or the custom name
    int set = -1;     // for TEXCOORD_n & co.
    bool custom = false;
};

Semantic parse_semantic(const std::string& name) {
    Semantic s;
    if (!name.empty() && name[0] == '_') {
        s.valid = s.custom = true;
        s.base = name;
        return s;
    }
    if (name == "POSITION" || name == "NORMAL" || name == "TANGENT") {
        s.valid = true;
        s.base = name;
        return s;
    }
    const std::size_t us = name.find('_');
    if (us == std::string::npos) return s;
    const std::string base = name.substr(0, us), digits = name.substr(us + 1);
    if (base != "TEXCOORD" && base != "COLOR" && base != "JOINTS" && base != "WEIGHTS") return s;
    if (digits.empty() || digits.size() > 6 || (digits.size() > 1 && digits[0] == '0') ||
        !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }))
        return s;
    s.valid = true;
    s.base = base;
    s.set = std::stoi(digits);
    return s;
}

struct Format {
    int components;
    int component_type;
    bool normalized;
};

bool matches(const AccessorInfo& a, const Format& f) {
    return a.components == f.components && a.component_type == f.component_type && a.normalized == f.normalized &&
           (a.type.rfind("MAT", 0) != 0);
}

std::string format_name(const Format& f) {
    static const char* types[] = {"", "SCALAR", "VEC2", "VEC3", "VEC4"};
    std::string s = std::string("{") + types[f.components] + ", " + component_type_name(f.component_type);
    if (f.normalized) s += " normalized";
    return s + "}";
}

// Allowed accessor formats of a vertex attribute (or morph target delta).
std::vector<Format> allowed_formats(const std::string& base, bool target, bool quantized) {
    std::vector<Format> f;
    auto ints = [&](int n, std::initializer_list<int> types, bool norm) {
        for (int t : types) f.push_back({n, t, norm});
    };
    if (!target) {
        if (base == "POSITION") {
            f.push_back({3, kFloat, false});
            if (quantized)
                for (bool norm : {false, true}) ints(3, {kByte, kUnsignedByte, kShort, kUnsignedShort}, norm);
        } else if (base == "NORMAL") {
            f.push_back({3, kFloat, false});
            if (quantized) ints(3, {kByte, kShort}, true);
        } else if (base == "TANGENT") {
            f.push_back({4, kFloat, false});
            if (quantized) ints(4, {kByte, kShort}, true);
        } else if (base == "TEXCOORD") {
            f.push_back({2, kFloat, false});
            ints(2, {kUnsignedByte, kUnsignedShort}, true);
            if (quantized) ints(2, {kByte, kShort}, true), ints(2, {kByte, kUnsignedByte, kShort, kUnsignedShort}, false);
        } else if (base == "COLOR") {
            for (int n : {3, 4}) f.push_back({n, kFloat, false}), ints(n, {kUnsignedByte, kUnsignedShort}, true);
        } else if (base == "JOINTS") {
            ints(4, {kUnsignedByte, kUnsignedShort}, false);
        } else if (base == "WEIGHTS") {
            f.push_back({4, kFloat, false});
            ints(4, {kUnsignedByte, kUnsignedShort}, true);
        }
    } else {
        const int n = base == "TEXCOORD" ? 2 : 3;
        if (base == "COLOR") {
            for (int m : {3, 4}) {
                f.push_back({m, kFloat, false});
                if (quantized) ints(m, {kByte, kUnsignedByte, kShort, kUnsignedShort}, true);
            }
        } else if (base == "POSITION" || base == "NORMAL" || base == "TANGENT" || base == "TEXCOORD") {
            f.push_back({n, kFloat, false});
            if (quantized) {
                ints(n, {kByte, kShort}, true);
                if (base == "POSITION" || base == "TEXCOORD") ints(n, {kByte, kShort}, false);
                if (base == "TEXCOORD") ints(n, {kUnsignedByte, kUnsignedShort}, true);
            }
        }
    }
    return f;
}

const AccessorInfo* accessor_at(Context& ctx, std::int64_t i) {
    if (i < 0 || std::size_t(i) >= ctx.accessors.size()) return nullptr;
    const AccessorInfo& a = ctx.accessors[std::size_t(i)];
    return a.defined ? &a : nullptr;
}

// Checks one attribute accessor of a primitive or morph target.
void check_attribute(Context& ctx, const Semantic& s, std::int64_t index, const std::string& path, bool target) {
    const AccessorInfo* a = accessor_at(ctx, index);
    if (!a) return;
    if (a->buffer_view >= 0) {
        ctx.use_view(a->buffer_view, ViewUsage::vertex, path);
        ctx.views[std::size_t(a->buffer_view)].vertex_accessors.push_back(index);
        const BufferViewInfo& v = ctx.views[std::size_t(a->buffer_view)];
        if (v.defined && (v.byte_offset + a->byte_offset) % 4 != 0)
            ctx.report.error(path, "vertex attribute data must be aligned to 4-byte boundaries");
    }
    if (a->component_type == kUnsignedInt) {
        ctx.report.error(path, "mesh attributes cannot use the UNSIGNED_INT component type");
        return;
    }
    if (s.custom) return;
    const auto formats = allowed_formats(s.base, target, ctx.uses("KHR_mesh_quantization"));
    if (formats.empty()) return;
    if (std::none_of(formats.begin(), formats.end(), [&](const Format& f) { return matches(*a, f); })) {
        std::string list;
        for (const Format& f : formats) list += (list.empty() ? "" : ", ") + format_name(f);
        ctx.report.error(path, "invalid accessor format " + a->format() + (a->normalized ? " normalized" : "") +
                                   " for " + s.base + "; must be one of " + list);
    }
    if (s.base == "POSITION" && (!a->has_min || !a->has_max))
        ctx.report.error(path, "accessor.min and accessor.max must be defined for POSITION");
}

// Every texture binding of a material: (JSON path, texCoord).
void texture_bindings(const Json& v, const std::string& path, bool transform_used,
                      std::vector<std::pair<std::string, std::int64_t>>& out) {
    if (!v.is_object()) return;
    for (auto it = v.begin(); it != v.end(); ++it) {
        const std::string& key = it.key();
        const std::string p = child_path(path, key);
        if (!it->is_object()) continue;
        if (key.size() > 7 && key.compare(key.size() - 7, 7, "Texture") == 0 && it->contains("index")) {
            std::int64_t tex_coord = 0;
            std::string where = p;
            if (const auto tc = it->find("texCoord"); tc != it->end() && is_integer(*tc)) tex_coord = as_integer(*tc);
            if (transform_used)
                if (const auto ext = it->find("extensions"); ext != it->end() && ext->is_object())
                    if (const auto tt = ext->find("KHR_texture_transform"); tt != ext->end() && tt->is_object())
                        if (const auto tc = tt->find("texCoord"); tc != tt->end() && is_integer(*tc)) {
                            tex_coord = as_integer(*tc);
                            where = child_path(child_path(p, "extensions"), "KHR_texture_transform");
                        }
            out.emplace_back(where, tex_coord);
            continue;
        }
        if (key == "extras") continue;
        texture_bindings(*it, p, transform_used, out);
    }
}

void check_material_link(Context& ctx, const ObjectReader& p, std::int64_t material,
                         const std::map<std::string, std::vector<int>>& sets) {
    const Json* mat = ctx.item("materials", std::size_t(material));
    if (!mat) return;
    const std::string mp = p.at("material");
    const auto tc = sets.find("TEXCOORD");
    const std::size_t texcoords = tc == sets.end() ? 0 : tc->second.size();
    auto& cached = ctx.material_bindings[std::size_t(material)];
    if (!cached) {
        cached.emplace();
        texture_bindings(*mat, child_path("materials", std::size_t(material)), ctx.uses("KHR_texture_transform"),
                         *cached);
    }
    for (const auto& [where, set] : *cached)
        if (set >= 0 && std::size_t(set) >= texcoords)
            ctx.report.error(mp, "material texture binding " + where + " needs attribute TEXCOORD_" +
                                     std::to_string(set) + " that the primitive does not have");

    // Normal-mapped shading needs a tangent space.
    const bool normal_map = mat->contains("normalTexture");
    bool needs_tangents = normal_map;
    if (const auto ext = mat->find("extensions"); ext != mat->end() && ext->is_object()) {
        if (const auto cc = ext->find("KHR_materials_clearcoat"); cc != ext->end() && cc->is_object() &&
                                                                 cc->contains("clearcoatNormalTexture"))
            needs_tangents = true;
        if (ext->contains("KHR_materials_anisotropy")) needs_tangents = true;
    }
    const Json* attrs = p.find("attributes");
    if (!needs_tangents || !attrs || !attrs->is_object() || attrs->contains("TANGENT")) return;
    if (normal_map || attrs->contains("NORMAL")) {
        // The validator calls the second case an error; this renderer ignores
        // textures, and with normals a tangent space can be generated anyway.
        ctx.report.warning(mp, "material needs a tangent space the primitive does not provide; it will be generated");
    } else {
        ctx.report.error(mp, "material needs a tangent space, but the primitive has neither TANGENT nor NORMAL and "
                             "the material has no normal map to generate it from");
    }
}

void check_variants(Context& ctx, const ObjectReader& p) {
    const Json* ext = p.find("extensions");
    if (!ext || !ext->is_object() || !ctx.uses("KHR_materials_variants")) return;
    const auto it = ext->find("KHR_materials_variants");
    if (it == ext->end() || !it->is_object()) return;
    ObjectReader v(ctx, *it, child_path(p.at("extensions"), "KHR_materials_variants"));
    v.known_members({"mappings"});
    const Json* mappings = v.array("mappings", true);
    if (!mappings) return;
    const bool root_defined = [&] {
        const auto re = ctx.root->find("extensions");
        return re != ctx.root->end() && re->is_object() && re->contains("KHR_materials_variants");
    }();
    std::set<std::int64_t> seen;
    for (std::size_t i = 0; i < mappings->size(); ++i) {
        const std::string mp = child_path(v.at("mappings"), i);
        if (!(*mappings)[i].is_object()) {
            ctx.report.error(mp, "must be an object, found " + describe((*mappings)[i]));
            continue;
        }
        ObjectReader m(ctx, (*mappings)[i], mp);
        m.known_members({"variants", "material", "name"});
        m.extensions(Kind::other);
        m.string("name", false);
        if (!root_defined) {
            ctx.report.error(mp, "requires extensions.KHR_materials_variants to be defined");
            continue;
        }
        std::vector<std::size_t> at;
        if (const auto variants = m.indices("variants", "KHR_materials_variants.variants", true, &at)) {
            for (std::size_t k = 0; k < variants->size(); ++k)
                if (!seen.insert((*variants)[k]).second)
                    ctx.report.error(child_path(m.at("variants"), at[k]),
                                     "variant " + std::to_string((*variants)[k]) +
                                         " is mapped more than once in this primitive");
        }
        m.index("material", "materials", true);
    }
}

// by_set[set] = accessor, growing the list (missing sets stay -1).
void set_at(std::vector<std::int64_t>& by_set, int set, std::int64_t accessor) {
    if (by_set.size() <= std::size_t(set)) by_set.resize(std::size_t(set) + 1, -1);
    by_set[std::size_t(set)] = accessor;
}

std::int64_t check_primitive(Context& ctx, std::size_t mesh, std::size_t index, const Json& obj,
                             const std::string& path) {
    ObjectReader p(ctx, obj, path);
    p.known_members({"attributes", "indices", "material", "mode", "targets"});
    p.extensions(Kind::primitive);
    PrimitiveInfo info;
    info.mesh = mesh;
    info.index = index;
    info.path = path;
    info.mode = int(p.int_enumeration("mode", false, {0, 1, 2, 3, 4, 5, 6}, true).value_or(4));

    // Attributes: names, formats, counts.
    std::map<std::string, std::vector<int>> sets;
    std::map<std::string, std::int64_t> base_counts;
    const Json* attrs = p.object("attributes", true);
    if (attrs && attrs->empty()) ctx.report.error(p.at("attributes"), "must not be empty");
    if (attrs) {
        const std::string ap = p.at("attributes");
        ObjectReader a(ctx, *attrs, ap);
        for (auto it = attrs->begin(); it != attrs->end(); ++it) {
            const std::string name = it.key();
            const std::string at = child_path(ap, name);
            const Semantic s = parse_semantic(name);
            if (!s.valid) ctx.report.error(at, "invalid attribute name '" + name + "'");
            const auto acc = a.index(name, "accessors", false);
            if (!acc) continue;
            if (s.valid) {
                if (s.set >= 0) sets[s.base].push_back(s.set);
                check_attribute(ctx, s, *acc, at, false);
            }
            if (const AccessorInfo* ai = accessor_at(ctx, *acc)) {
                base_counts[name] = ai->count;
                if (info.vertex_count < 0) info.vertex_count = ai->count;
                else if (ai->count != info.vertex_count)
                    ctx.report.error(at, "accessor " + std::to_string(*acc) + " has " + std::to_string(ai->count) +
                                             " elements, other attributes of the primitive have " +
                                             std::to_string(info.vertex_count));
            }
            if (name == "POSITION") info.position = *acc;
            else if (name == "NORMAL") info.normal = *acc;
            else if (name == "TANGENT") info.tangent = *acc;
            else if (s.base == "JOINTS") set_at(info.joints, s.set, *acc);
            else if (s.base == "WEIGHTS") set_at(info.weights, s.set, *acc);
            else if (s.base == "COLOR") info.colors.push_back(*acc);
        }
        for (auto& [base, list] : sets) {
            std::sort(list.begin(), list.end());
            if (list.back() + 1 != int(list.size()))
                ctx.report.error(ap, "indices of " + base + "_n attributes must start at 0 and be continuous (expected " +
                                         std::to_string(list.back() + 1) + ", found " + std::to_string(list.size()) + ")");
        }
        const std::size_t joints = sets.count("JOINTS") ? sets["JOINTS"].size() : 0;
        const std::size_t weights = sets.count("WEIGHTS") ? sets["WEIGHTS"].size() : 0;
        if (joints != weights)
            ctx.report.error(ap, "number of JOINTS_n attributes (" + std::to_string(joints) +
                                     ") does not match the number of WEIGHTS_n (" + std::to_string(weights) + ")");
        if (!attrs->contains("POSITION")) ctx.report.warning(ap, "no POSITION attribute");
        if (attrs->contains("TANGENT") && !attrs->contains("NORMAL"))
            ctx.report.warning(child_path(ap, "TANGENT"), "TANGENT attribute without NORMAL");
    }

    // Indices.
    if (const auto ind = p.index("indices", "accessors", false)) {
        info.indices = *ind;
        if (const AccessorInfo* a = accessor_at(ctx, *ind)) {
            const std::string ip = p.at("indices");
            if (a->components != 1 || a->normalized ||
                (a->component_type != kUnsignedByte && a->component_type != kUnsignedShort &&
                 a->component_type != kUnsignedInt))
                ctx.report.error(ip, "invalid indices accessor format " + a->format() +
                                         "; must be SCALAR UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT");
            if (a->buffer_view >= 0) {
                ctx.use_view(a->buffer_view, ViewUsage::index, ip);
                if (ctx.views[std::size_t(a->buffer_view)].byte_stride != 0)
                    ctx.report.error(ip, "bufferView of an indices accessor must not define byteStride");
            }
        }
    }
    if (const auto mat = p.index("material", "materials", false)) check_material_link(ctx, p, *mat, sets);

    // Morph targets.
    std::int64_t targets_count = 0;
    if (const Json* targets = p.array("targets", false)) {
        targets_count = std::int64_t(targets->size());
        for (std::size_t t = 0; t < targets->size(); ++t) {
            const std::string tp = child_path(p.at("targets"), t);
            const Json& target = (*targets)[t];
            if (!target.is_object()) {
                ctx.report.error(tp, "must be an object, found " + describe(target));
                continue;
            }
            if (target.empty()) ctx.report.error(tp, "must not be empty");
            ObjectReader tr(ctx, target, tp);
            for (auto it = target.begin(); it != target.end(); ++it) {
                const std::string name = it.key();
                const std::string at = child_path(tp, name);
                const Semantic s = parse_semantic(name);
                const bool allowed = s.valid && s.base != "JOINTS" && s.base != "WEIGHTS";
                if (!allowed) ctx.report.error(at, "invalid morph target attribute name '" + name + "'");
                const auto acc = tr.index(name, "accessors", false);
                const auto base = base_counts.find(name);
                if (!attrs || !attrs->contains(name))
                    ctx.report.error(at, "morph target attribute " + name + " has no base attribute in the primitive");
                if (!acc) continue;
                if (allowed) check_attribute(ctx, s, *acc, at, true);
                if (const AccessorInfo* ai = accessor_at(ctx, *acc); ai && base != base_counts.end() &&
                                                                      ai->count != base->second)
                    ctx.report.error(at, "accessor " + std::to_string(*acc) + " has " + std::to_string(ai->count) +
                                             " elements, the base attribute has " + std::to_string(base->second));
            }
        }
    } else if (p.has("targets")) {
        targets_count = -1;
    }
    check_variants(ctx, p);
    ctx.primitives.push_back(std::move(info));
    return targets_count;
}

void check_mesh(Context& ctx, std::size_t mesh, const Json& obj, const std::string& path) {
    ObjectReader m(ctx, obj, path);
    m.known_members({"primitives", "weights", "name"});
    m.extensions(Kind::mesh);
    m.string("name", false);
    const Json* prims = m.array("primitives", true);
    std::int64_t targets = -1;
    bool consistent = true;
    if (prims) {
        for (std::size_t i = 0; i < prims->size(); ++i) {
            const std::string pp = child_path(m.at("primitives"), i);
            if (!(*prims)[i].is_object()) {
                ctx.report.error(pp, "must be an object, found " + describe((*prims)[i]));
                consistent = false;
                continue;
            }
            const std::size_t first = ctx.primitives.size();
            const std::int64_t t = check_primitive(ctx, mesh, i, (*prims)[i], pp);
            if (ctx.primitives.size() > first) {
                const PrimitiveInfo& info = ctx.primitives.back();
                if (!info.joints.empty()) ctx.mesh_skinned[mesh] = 1;
            }
            if (t < 0) {
                consistent = false;
                continue;
            }
            if (i == 0 || targets < 0) {
                if (i == 0) targets = t;
            } else if (t != targets) {
                ctx.report.error((*prims)[i].contains("targets") ? child_path(pp, "targets") : pp,
                                 "all primitives must have the same number of morph targets (" +
                                     std::to_string(targets) + " in primitive 0, " + std::to_string(t) + " here)");
                consistent = false;
            }
        }
    }
    if (const auto weights = m.numbers("weights", false, {})) {
        if (consistent && targets >= 0 && std::int64_t(weights->size()) != targets)
            ctx.report.error(m.at("weights"), "weights has " + std::to_string(weights->size()) +
                                                  " elements, but there are " + std::to_string(targets) +
                                                  " morph targets");
    }
    ctx.mesh_targets[mesh] = consistent ? targets : -1;
}

} // namespace

void check_meshes(Context& ctx) {
    const std::size_t n = ctx.size("meshes");
    ctx.mesh_targets.assign(n, -1);
    ctx.mesh_skinned.assign(n, 0);
    ctx.material_bindings.assign(ctx.size("materials"), std::nullopt);
    for (std::size_t i = 0; i < n; ++i)
        if (const Json* o = ctx.item("meshes", i)) check_mesh(ctx, i, *o, child_path("meshes", i));

    // Two or more vertex accessors in one bufferView need its byteStride.
    for (std::size_t v = 0; v < ctx.views.size(); ++v) {
        BufferViewInfo& view = ctx.views[v];
        std::vector<std::int64_t>& users = view.vertex_accessors;
        std::sort(users.begin(), users.end());
        users.erase(std::unique(users.begin(), users.end()), users.end());
        if (users.size() > 1 && view.defined && view.byte_stride == 0)
            ctx.report.error(child_path("bufferViews", v), "byteStride must be defined: accessors " +
                                                               std::to_string(users[0]) + " and " +
                                                               std::to_string(users[1]) +
                                                               " use this bufferView for vertex data");
    }

    // Values of indices and of normal, tangent and colour attributes.
    for (const PrimitiveInfo& p : ctx.primitives) {
        if (p.indices >= 0)
            ctx.data_checks.push_back({DataRule::indices, p.indices, child_path(p.path, "indices"),
                                       std::max<std::int64_t>(p.vertex_count, 0), false});
        const std::string ap = child_path(p.path, "attributes");
        if (p.normal >= 0)
            ctx.data_checks.push_back({DataRule::unit_vector, p.normal, child_path(ap, "NORMAL"), 0, false});
        if (p.tangent >= 0)
            ctx.data_checks.push_back({DataRule::tangent, p.tangent, child_path(ap, "TANGENT"), 0, false});
        for (std::int64_t c : p.colors) ctx.data_checks.push_back({DataRule::color, c, ap, 0, false});
    }
}

} // namespace pm::detail::gltf
