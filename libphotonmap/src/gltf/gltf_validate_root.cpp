// Root object, asset, extension declarations, cameras and the root-level
// extensions (KHR_lights_punctual, KHR_materials_variants).
#include "gltf_validation_context.hpp"

#include <cmath>
#include <regex>

namespace pm::detail::gltf {

namespace {

constexpr const char* kCollections[] = {"accessors", "animations", "buffers", "bufferViews", "cameras",
                                        "images",    "materials",  "meshes",  "nodes",       "samplers",
                                        "scenes",    "skins",      "textures"};

// "2.0" -> {2, 0}; nothing when the pattern ^[0-9]+\.[0-9]+$ does not match.
std::optional<std::pair<long, long>> parse_version(const std::string& s) {
    static const std::regex pattern("^([0-9]+)\\.([0-9]+)$");
    std::smatch m;
    if (!std::regex_match(s, m, pattern)) return std::nullopt;
    return std::make_pair(std::strtol(m[1].str().c_str(), nullptr, 10), std::strtol(m[2].str().c_str(), nullptr, 10));
}

void check_asset(Context& ctx, const ObjectReader& root) {
    const Json* asset = root.object("asset", true);
    if (!asset) return;
    ObjectReader a(ctx, *asset, "asset");
    a.known_members({"copyright", "generator", "version", "minVersion"});
    a.extensions(Kind::asset);
    a.string("copyright", false);
    a.string("generator", false);
    const auto version = a.string("version", true);
    std::optional<std::pair<long, long>> v;
    if (version) {
        v = parse_version(*version);
        if (!v) ctx.report.error(a.at("version"), "'" + *version + "' does not match <major>.<minor>");
        else if (v->first != 2)
            ctx.report.error(a.at("version"), "unknown glTF major version " + std::to_string(v->first));
        else if (v->second > 0)
            ctx.report.warning(a.at("version"), "unknown glTF minor version " + std::to_string(v->second));
    }
    if (const auto min_version = a.string("minVersion", false)) {
        const auto mv = parse_version(*min_version);
        if (!mv) ctx.report.error(a.at("minVersion"), "'" + *min_version + "' does not match <major>.<minor>");
        else if (v && *mv > *v)
            ctx.report.error(a.at("minVersion"), "minVersion " + *min_version + " is greater than version " + *version);
    }
}

// An array of unique strings, reported element by element.
std::vector<std::string> string_set(Context& ctx, const ObjectReader& r, std::string_view key) {
    std::vector<std::string> out;
    const Json* arr = r.array(key, false);
    if (!arr) return out;
    for (std::size_t i = 0; i < arr->size(); ++i) {
        const Json& e = (*arr)[i];
        const std::string p = child_path(r.at(key), i);
        if (!e.is_string()) {
            ctx.report.error(p, "must be a string, found " + describe(e));
            continue;
        }
        const std::string s = e.get<std::string>();
        if (std::find(out.begin(), out.end(), s) != out.end()) {
            ctx.report.error(p, "duplicate element '" + s + "'");
            continue;
        }
        out.push_back(s);
    }
    return out;
}

void check_extension_declarations(Context& ctx, const ObjectReader& root) {
    for (const std::string& e : string_set(ctx, root, "extensionsUsed")) ctx.extensions_used.insert(e);
    const std::vector<std::string> required = string_set(ctx, root, "extensionsRequired");
    if (root.has("extensionsRequired") && !root.has("extensionsUsed"))
        ctx.report.error(root.at("extensionsRequired"), "requires 'extensionsUsed' to be defined");
    for (std::size_t i = 0; i < required.size(); ++i) {
        ctx.extensions_required.insert(required[i]);
        if (!ctx.uses(required[i]))
            ctx.report.error(child_path(root.at("extensionsRequired"), i),
                             "extension '" + required[i] + "' is required but not in extensionsUsed");
    }
    // Extensions that change how data must be read cannot be optional.
    if (const Json* used = root.find("extensionsUsed"); used && used->is_array())
        for (std::size_t i = 0; i < used->size(); ++i)
            if ((*used)[i] == "KHR_mesh_quantization" && !ctx.extensions_required.count("KHR_mesh_quantization"))
                ctx.report.error(child_path(root.at("extensionsUsed"), i),
                                 "extension 'KHR_mesh_quantization' cannot be optional (add it to extensionsRequired)");
}

void check_collections(Context& ctx, const ObjectReader& root) {
    for (const char* name : kCollections) {
        const Json* arr = root.array(name, false);
        if (!arr) continue;
        for (std::size_t i = 0; i < arr->size(); ++i)
            if (!(*arr)[i].is_object())
                ctx.report.error(child_path(name, i), "must be an object, found " + describe((*arr)[i]));
    }
    root.index("scene", "scenes", false);
}

void check_camera(Context& ctx, const Json& obj, const std::string& path) {
    ObjectReader c(ctx, obj, path);
    c.known_members({"orthographic", "perspective", "type", "name"});
    c.extensions(Kind::camera);
    c.string("name", false);
    const auto type = c.enumeration("type", true, {"perspective", "orthographic"});
    if (c.has("perspective") && c.has("orthographic")) {
        ctx.report.error(path, "exactly one of 'orthographic' and 'perspective' must be defined");
        return;
    }
    if (type == "perspective") {
        const Json* p = c.object("perspective", true);
        if (!p) return;
        ObjectReader r(ctx, *p, c.at("perspective"));
        r.known_members({"aspectRatio", "yfov", "zfar", "znear"});
        r.extensions(Kind::other);
        r.number("aspectRatio", false, above(0.0));
        const auto yfov = r.number("yfov", true, above(0.0));
        const auto zfar = r.number("zfar", false, above(0.0));
        const auto znear = r.number("znear", true, above(0.0));
        if (yfov && *yfov >= 3.14159265358979323846) ctx.report.warning(r.at("yfov"), "yfov should be less than pi");
        if (zfar && znear && *zfar <= *znear) ctx.report.error(r.path(), "zfar must be greater than znear");
    } else if (type == "orthographic") {
        const Json* o = c.object("orthographic", true);
        if (!o) return;
        ObjectReader r(ctx, *o, c.at("orthographic"));
        r.known_members({"xmag", "ymag", "zfar", "znear"});
        r.extensions(Kind::other);
        const auto xmag = r.number("xmag", true);
        const auto ymag = r.number("ymag", true);
        const auto zfar = r.number("zfar", true, above(0.0));
        const auto znear = r.number("znear", true, at_least(0.0));
        for (const auto& [key, mag] : {std::pair{"xmag", xmag}, std::pair{"ymag", ymag}}) {
            if (!mag) continue;
            if (*mag == 0.0) ctx.report.error(r.at(key), "xmag and ymag must not be zero");
            else if (*mag < 0.0) ctx.report.warning(r.at(key), "xmag and ymag should not be negative");
        }
        if (zfar && znear && *zfar <= *znear) ctx.report.error(r.path(), "zfar must be greater than znear");
    }
}

void check_lights(Context& ctx, const Json& ext, const std::string& path) {
    ObjectReader r(ctx, ext, path);
    r.known_members({"lights"});
    const Json* lights = r.array("lights", true);
    if (!lights) return;
    for (std::size_t i = 0; i < lights->size(); ++i) {
        const std::string lp = child_path(r.at("lights"), i);
        if (!(*lights)[i].is_object()) {
            ctx.report.error(lp, "must be an object, found " + describe((*lights)[i]));
            continue;
        }
        ObjectReader l(ctx, (*lights)[i], lp);
        l.known_members({"name", "color", "intensity", "spot", "type", "range"});
        l.extensions(Kind::other);
        l.string("name", false);
        l.numbers("color", false, {3}, unit_interval());
        l.number("intensity", false, at_least(0.0));
        l.number("range", false, above(0.0));
        const auto type = l.enumeration("type", true, {"directional", "point", "spot"});
        if (type == "spot") {
            const Json* spot = l.object("spot", true);
            if (!spot) continue;
            ObjectReader s(ctx, *spot, l.at("spot"));
            s.known_members({"innerConeAngle", "outerConeAngle"});
            s.extensions(Kind::other);
            const double half_pi = 1.5707963267948966;
            const auto inner = s.number("innerConeAngle", false, {0.0, half_pi, false, true});
            const auto outer = s.number("outerConeAngle", false, {0.0, half_pi, true, false});
            const double in = inner.value_or(0.0), out = outer.value_or(0.7853981633974483);
            if ((inner || !s.has("innerConeAngle")) && (outer || !s.has("outerConeAngle")) && out <= in)
                ctx.report.error(s.at("outerConeAngle"), "outerConeAngle (" + format_number(out) +
                                                             ") must be greater than innerConeAngle (" +
                                                             format_number(in) + ")");
        }
    }
}

void check_variants(Context& ctx, const Json& ext, const std::string& path) {
    ObjectReader r(ctx, ext, path);
    r.known_members({"variants"});
    const Json* variants = r.array("variants", true);
    if (!variants) return;
    for (std::size_t i = 0; i < variants->size(); ++i) {
        const std::string vp = child_path(r.at("variants"), i);
        if (!(*variants)[i].is_object()) {
            ctx.report.error(vp, "must be an object, found " + describe((*variants)[i]));
            continue;
        }
        ObjectReader v(ctx, (*variants)[i], vp);
        v.known_members({"name"});
        v.extensions(Kind::other);
        v.string("name", true);
    }
}

} // namespace

void check_root(Context& ctx) {
    ObjectReader root(ctx, *ctx.root, "");
    root.known_members({"extensionsUsed", "extensionsRequired", "accessors", "animations", "asset", "buffers",
                        "bufferViews", "cameras", "images", "materials", "meshes", "nodes", "samplers", "scene",
                        "scenes", "skins", "textures"});
    check_extension_declarations(ctx, root);
    check_asset(ctx, root);
    check_collections(ctx, root);
    root.extensions(Kind::root);
}

void check_cameras(Context& ctx) {
    for (std::size_t i = 0; i < ctx.size("cameras"); ++i)
        if (const Json* c = ctx.item("cameras", i)) check_camera(ctx, *c, child_path("cameras", i));
}

void check_root_extensions(Context& ctx) {
    const auto exts = ctx.root->find("extensions");
    if (exts == ctx.root->end() || !exts->is_object()) return;
    if (const auto l = exts->find("KHR_lights_punctual"); l != exts->end() && l->is_object() && ctx.uses(l.key()))
        check_lights(ctx, *l, "extensions.KHR_lights_punctual");
    if (const auto v = exts->find("KHR_materials_variants"); v != exts->end() && v->is_object() && ctx.uses(v.key()))
        check_variants(ctx, *v, "extensions.KHR_materials_variants");
}

} // namespace pm::detail::gltf
