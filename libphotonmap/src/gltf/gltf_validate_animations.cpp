// Animations: samplers (input/output accessors) and channels (targets,
// output formats and counts), including KHR_animation_pointer targets.
#include "gltf_validation_context.hpp"

#include <map>
#include <regex>

namespace pm::detail::gltf {

namespace {

struct SamplerInfo {
    std::int64_t input = -1, output = -1;
    std::string interpolation = "LINEAR";
};

const AccessorInfo* defined_accessor(Context& ctx, std::int64_t i) {
    if (i < 0) return nullptr;
    const AccessorInfo& a = ctx.accessors[std::size_t(i)];
    return a.defined ? &a : nullptr;
}

void no_stride(Context& ctx, const AccessorInfo& a, const std::string& path) {
    if (a.buffer_view < 0) return;
    ctx.use_view(a.buffer_view, ViewUsage::other, path);
    if (ctx.views[std::size_t(a.buffer_view)].byte_stride != 0)
        ctx.report.error(path, "bufferView of an animation sampler accessor must not define byteStride");
}

SamplerInfo check_sampler(Context& ctx, const Json& obj, const std::string& path) {
    ObjectReader s(ctx, obj, path);
    s.known_members({"input", "interpolation", "output"});
    s.extensions(Kind::animation_sampler);
    SamplerInfo info;
    info.interpolation = s.enumeration("interpolation", false, {"LINEAR", "STEP", "CUBICSPLINE"}).value_or("LINEAR");
    info.input = s.index("input", "accessors", true).value_or(-1);
    info.output = s.index("output", "accessors", true).value_or(-1);
    if (const AccessorInfo* in = defined_accessor(ctx, info.input)) {
        const std::string ip = s.at("input");
        if (in->type != "SCALAR" || in->component_type != kFloat || in->normalized)
            ctx.report.error(ip, "invalid animation input accessor format " + in->format() + "; must be {SCALAR, FLOAT}");
        if (!in->has_min || !in->has_max)
            ctx.report.error(ip, "accessor.min and accessor.max must be defined for animation input");
        if (info.interpolation == "CUBICSPLINE" && in->count < 2)
            ctx.report.error(ip, "CUBICSPLINE interpolation needs at least 2 keyframes, found " + std::to_string(in->count));
        no_stride(ctx, *in, ip);
        ctx.data_checks.push_back({DataRule::animation_input, info.input, ip, 0, false});
    }
    if (const AccessorInfo* out = defined_accessor(ctx, info.output)) no_stride(ctx, *out, s.at("output"));
    return info;
}

bool output_format_ok(const AccessorInfo& a, const std::string& path_name) {
    const bool float_plain = a.component_type == kFloat && !a.normalized;
    const bool norm_int = a.normalized && (a.component_type == kByte || a.component_type == kUnsignedByte ||
                                           a.component_type == kShort || a.component_type == kUnsignedShort);
    if (path_name == "translation" || path_name == "scale") return a.type == "VEC3" && float_plain;
    if (path_name == "rotation") return a.type == "VEC4" && (float_plain || norm_int);
    if (path_name == "weights") return a.type == "SCALAR" && (float_plain || norm_int);
    return true;
}

const char* output_format_list(const std::string& path_name) {
    if (path_name == "rotation") return "{VEC4, FLOAT} or normalized {VEC4, (UNSIGNED_)BYTE/SHORT}";
    if (path_name == "weights") return "{SCALAR, FLOAT} or normalized {SCALAR, (UNSIGNED_)BYTE/SHORT}";
    return "{VEC3, FLOAT}";
}

void check_animation(Context& ctx, const Json& obj, const std::string& path) {
    ObjectReader a(ctx, obj, path);
    a.known_members({"channels", "samplers", "name"});
    a.extensions(Kind::animation);
    a.string("name", false);
    std::vector<SamplerInfo> samplers;
    std::vector<bool> sampler_ok;
    const Json* sarr = a.array("samplers", true);
    if (sarr)
        for (std::size_t i = 0; i < sarr->size(); ++i) {
            const std::string sp = child_path(a.at("samplers"), i);
            if (!(*sarr)[i].is_object()) {
                ctx.report.error(sp, "must be an object, found " + describe((*sarr)[i]));
                samplers.emplace_back();
                sampler_ok.push_back(false);
                continue;
            }
            samplers.push_back(check_sampler(ctx, (*sarr)[i], sp));
            sampler_ok.push_back(true);
        }
    const Json* carr = a.array("channels", true);
    if (!carr) return;
    const bool pointers = ctx.uses("KHR_animation_pointer");
    std::map<std::pair<std::int64_t, std::string>, std::size_t> targets;
    for (std::size_t c = 0; c < carr->size(); ++c) {
        const std::string cp = child_path(a.at("channels"), c);
        if (!(*carr)[c].is_object()) {
            ctx.report.error(cp, "must be an object, found " + describe((*carr)[c]));
            continue;
        }
        ObjectReader ch(ctx, (*carr)[c], cp);
        ch.known_members({"sampler", "target"});
        ch.extensions(Kind::animation_channel);
        std::optional<std::int64_t> sampler;
        if (const Json* sv = ch.find("sampler")) {
            if (!is_integer(*sv) || as_integer(*sv) < 0)
                ctx.report.error(ch.at("sampler"), "index must be a non-negative integer, found " + describe(*sv));
            else if (std::size_t(as_integer(*sv)) >= samplers.size())
                ctx.report.error(ch.at("sampler"), "unresolved reference: sampler " + std::to_string(as_integer(*sv)) +
                                                       " does not exist (" + std::to_string(samplers.size()) +
                                                       " defined)");
            else
                sampler = as_integer(*sv);
        } else {
            ch.require("sampler");
        }
        const Json* target = ch.object("target", true);
        if (!target) continue;
        ObjectReader t(ctx, *target, ch.at("target"));
        t.known_members({"node", "path"});
        t.extensions(Kind::animation_target);
        const auto node = t.index("node", "nodes", false);
        std::optional<std::string> tpath;
        if (pointers) tpath = t.enumeration("path", true, {"translation", "rotation", "scale", "weights", "pointer"});
        else tpath = t.enumeration("path", true, {"translation", "rotation", "scale", "weights"});

        // KHR_animation_pointer: the pointer replaces node and path.
        if (const Json* ext = t.find("extensions"); ext && ext->is_object() && pointers) {
            const auto ap = ext->find("KHR_animation_pointer");
            if (ap != ext->end() && ap->is_object()) {
                ObjectReader p(ctx, *ap, child_path(t.at("extensions"), "KHR_animation_pointer"));
                p.known_members({"pointer"});
                if (const auto ptr = p.string("pointer", true)) {
                    static const std::regex pattern("^(?:/(?:[^/~]|~0|~1)*)*$");
                    if (!std::regex_match(*ptr, pattern))
                        ctx.report.error(p.at("pointer"), "'" + *ptr + "' is not a JSON pointer");
                }
                if (t.has("node")) ctx.report.error(p.path(), "the channel target must not define 'node' with this extension");
                if (tpath && *tpath != "pointer")
                    ctx.report.error(p.path(), "the channel target path must be 'pointer' with this extension, found '" +
                                                   *tpath + "'");
                continue;
            }
        }
        if (!tpath || !node) continue;
        const std::string& pname = *tpath;
        const Json* n = ctx.item("nodes", std::size_t(*node));
        if (n && n->contains("matrix") && pname != "weights" && pname != "pointer")
            ctx.report.error(t.path(), "cannot animate " + pname + " of node " + std::to_string(*node) +
                                           ", which defines a matrix");
        std::int64_t morph_targets = -1;
        if (n) {
            const auto mesh = n->find("mesh");
            if (mesh != n->end() && is_integer(*mesh) && as_integer(*mesh) >= 0 &&
                std::size_t(as_integer(*mesh)) < ctx.mesh_targets.size())
                morph_targets = ctx.mesh_targets[std::size_t(as_integer(*mesh))];
            else if (mesh == n->end())
                morph_targets = 0;
            if (pname != "weights" && n->contains("skin") && pname != "pointer")
                ctx.report.warning(t.path(), "animated transforms do not affect a skinned mesh");
        }
        if (pname == "weights" && morph_targets == 0)
            ctx.report.error(t.path(), "cannot animate weights of node " + std::to_string(*node) +
                                           ", whose mesh has no morph targets");
        if (pname != "pointer") {
            const auto key = std::make_pair(*node, pname);
            if (const auto it = targets.find(key); it != targets.end())
                ctx.report.error(t.path(), "same target as channel " + std::to_string(it->second));
            else
                targets.emplace(key, c);
        }

        // The sampler's output must suit the path.
        if (!sampler || !sampler_ok[std::size_t(*sampler)]) continue;
        const SamplerInfo& s = samplers[std::size_t(*sampler)];
        const AccessorInfo* in = defined_accessor(ctx, s.input);
        const AccessorInfo* out = defined_accessor(ctx, s.output);
        if (!out) continue;
        const std::string sp = ch.at("sampler");
        if (!output_format_ok(*out, pname)) {
            ctx.report.error(sp, "invalid animation output accessor format " + out->format() + " for path '" + pname +
                                     "'; must be " + output_format_list(pname));
            continue;
        }
        if (in && (pname != "weights" || morph_targets > 0)) {
            // Counts are at most 2^53 (size_range), morph targets far fewer: no overflow.
            const std::int64_t per_key = pname == "weights" ? morph_targets : 1;
            const __int128 expected = __int128(in->count) * per_key * (s.interpolation == "CUBICSPLINE" ? 3 : 1);
            if (__int128(out->count) != expected)
                ctx.report.error(sp, "animation output accessor should have " + std::to_string(std::uint64_t(expected)) +
                                         " elements (" + std::to_string(in->count) + " keyframes), found " +
                                         std::to_string(out->count));
        }
        if (pname == "rotation")
            ctx.data_checks.push_back({DataRule::rotation_output, s.output, sp, 0, s.interpolation == "CUBICSPLINE"});
    }
}

} // namespace

void check_animations(Context& ctx) {
    for (std::size_t i = 0; i < ctx.size("animations"); ++i)
        if (const Json* o = ctx.item("animations", i)) check_animation(ctx, *o, child_path("animations", i));
}

} // namespace pm::detail::gltf
