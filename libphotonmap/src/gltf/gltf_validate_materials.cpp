// Materials (core and KHR_materials_* extensions), textures and samplers.
#include "gltf_validation_context.hpp"

#include <algorithm>

namespace pm::detail::gltf {

namespace {

const Json* extension_object(const ObjectReader& r, std::string_view name) {
    const Json* ext = r.find("extensions");
    if (!ext || !ext->is_object()) return nullptr;
    const auto it = ext->find(name);
    return it != ext->end() && it->is_object() ? &*it : nullptr;
}

void check_material_extensions(Context& ctx, const ObjectReader& m, const Json& material) {
    const std::string ext_path = m.at("extensions");
    auto reader = [&](std::string_view name) -> std::optional<ObjectReader> {
        if (const Json* e = extension_object(m, name); e && ctx.uses(name))
            return ObjectReader(ctx, *e, child_path(ext_path, name));
        return std::nullopt;
    };

    if (auto e = reader("KHR_materials_emissive_strength")) {
        e->known_members({"emissiveStrength"});
        e->number("emissiveStrength", false, at_least(0.0));
        const auto ef = material.find("emissiveFactor");
        bool zero = ef == material.end();
        if (!zero && ef->is_array())
            zero = std::all_of(ef->begin(), ef->end(), [](const Json& v) { return v.is_number() && v.get<double>() == 0.0; });
        if (zero) ctx.report.warning(e->path(), "emissive strength has no effect when emissiveFactor is zero");
    }
    if (auto e = reader("KHR_materials_ior")) {
        e->known_members({"ior"});
        if (const auto ior = e->number("ior", false); ior && *ior != 0.0 && *ior < 1.0)
            ctx.report.error(e->at("ior"), "value " + format_number(*ior) + " is out of range (0 or >= 1)");
    }
    if (auto e = reader("KHR_materials_specular")) {
        e->known_members({"specularFactor", "specularTexture", "specularColorFactor", "specularColorTexture"});
        e->number("specularFactor", false, unit_interval());
        e->texture_info("specularTexture");
        e->numbers("specularColorFactor", false, {3}, at_least(0.0));
        e->texture_info("specularColorTexture");
    }
    if (auto e = reader("KHR_materials_transmission")) {
        e->known_members({"transmissionFactor", "transmissionTexture"});
        e->number("transmissionFactor", false, unit_interval());
        e->texture_info("transmissionTexture");
    }
    if (auto e = reader("KHR_materials_volume")) {
        e->known_members({"thicknessFactor", "thicknessTexture", "attenuationDistance", "attenuationColor"});
        e->number("thicknessFactor", false, at_least(0.0));
        e->texture_info("thicknessTexture");
        e->number("attenuationDistance", false, above(0.0));
        e->numbers("attenuationColor", false, {3}, unit_interval());
        if (!extension_object(m, "KHR_materials_transmission") && !extension_object(m, "KHR_materials_diffuse_transmission"))
            ctx.report.warning(e->path(), "volume needs an extension that lets light through the surface");
    }
    if (auto e = reader("KHR_materials_clearcoat")) {
        e->known_members({"clearcoatFactor", "clearcoatTexture", "clearcoatRoughnessFactor",
                          "clearcoatRoughnessTexture", "clearcoatNormalTexture"});
        e->number("clearcoatFactor", false, unit_interval());
        e->texture_info("clearcoatTexture");
        e->number("clearcoatRoughnessFactor", false, unit_interval());
        e->texture_info("clearcoatRoughnessTexture");
        e->texture_info("clearcoatNormalTexture", {"scale"});
    }
    if (auto e = reader("KHR_materials_sheen")) {
        e->known_members({"sheenColorFactor", "sheenColorTexture", "sheenRoughnessFactor", "sheenRoughnessTexture"});
        e->numbers("sheenColorFactor", false, {3}, unit_interval());
        e->texture_info("sheenColorTexture");
        e->number("sheenRoughnessFactor", false, unit_interval());
        e->texture_info("sheenRoughnessTexture");
    }
    if (auto e = reader("KHR_materials_iridescence")) {
        e->known_members({"iridescenceFactor", "iridescenceTexture", "iridescenceIor", "iridescenceThicknessMinimum",
                          "iridescenceThicknessMaximum", "iridescenceThicknessTexture"});
        e->number("iridescenceFactor", false, unit_interval());
        e->texture_info("iridescenceTexture");
        e->number("iridescenceIor", false, at_least(1.0));
        e->number("iridescenceThicknessMinimum", false, at_least(0.0));
        e->number("iridescenceThicknessMaximum", false, at_least(0.0));
        e->texture_info("iridescenceThicknessTexture");
    }
    if (auto e = reader("KHR_materials_anisotropy")) {
        e->known_members({"anisotropyStrength", "anisotropyRotation", "anisotropyTexture"});
        e->number("anisotropyStrength", false, unit_interval());
        e->number("anisotropyRotation", false);
        e->texture_info("anisotropyTexture");
    }
    if (auto e = reader("KHR_materials_dispersion")) {
        e->known_members({"dispersion"});
        e->number("dispersion", false, at_least(0.0));
    }
    if (auto e = reader("KHR_materials_unlit")) e->known_members({});
    if (auto e = reader("KHR_materials_pbrSpecularGlossiness")) {
        e->known_members({"diffuseFactor", "diffuseTexture", "specularFactor", "glossinessFactor",
                          "specularGlossinessTexture"});
        e->numbers("diffuseFactor", false, {4}, unit_interval());
        e->texture_info("diffuseTexture");
        e->numbers("specularFactor", false, {3}, unit_interval());
        e->number("glossinessFactor", false, unit_interval());
        e->texture_info("specularGlossinessTexture");
    }
}

void check_material(Context& ctx, const Json& obj, const std::string& path) {
    ObjectReader m(ctx, obj, path);
    m.known_members({"name", "pbrMetallicRoughness", "normalTexture", "occlusionTexture", "emissiveTexture",
                     "emissiveFactor", "alphaMode", "alphaCutoff", "doubleSided"});
    m.extensions(Kind::material);
    m.string("name", false);
    if (const Json* pbr = m.object("pbrMetallicRoughness", false)) {
        ObjectReader p(ctx, *pbr, m.at("pbrMetallicRoughness"));
        p.known_members({"baseColorFactor", "baseColorTexture", "metallicFactor", "roughnessFactor",
                         "metallicRoughnessTexture"});
        p.extensions(Kind::other);
        p.numbers("baseColorFactor", false, {4}, unit_interval());
        p.texture_info("baseColorTexture");
        p.number("metallicFactor", false, unit_interval());
        p.number("roughnessFactor", false, unit_interval());
        p.texture_info("metallicRoughnessTexture");
    }
    m.texture_info("normalTexture", {"scale"});
    m.texture_info("occlusionTexture", {"strength"});
    m.texture_info("emissiveTexture");
    m.numbers("emissiveFactor", false, {3}, unit_interval());
    const auto mode = m.enumeration("alphaMode", false, {"OPAQUE", "MASK", "BLEND"});
    if (m.number("alphaCutoff", false, at_least(0.0)) && mode.value_or("OPAQUE") != "MASK")
        ctx.report.warning(m.at("alphaCutoff"), "alphaCutoff is used only with alphaMode MASK");
    m.boolean("doubleSided");
    check_material_extensions(ctx, m, obj);
}

void check_texture(Context& ctx, const Json& obj, const std::string& path) {
    ObjectReader t(ctx, obj, path);
    t.known_members({"sampler", "source", "name"});
    t.extensions(Kind::texture);
    t.string("name", false);
    t.index("sampler", "samplers", false);
    auto check_source = [&](const ObjectReader& r, std::initializer_list<std::string_view> valid) {
        const auto source = r.index("source", "images", false);
        if (!source) return;
        const std::string& mime = ctx.image_mime[std::size_t(*source)];
        if (!mime.empty() && std::find(valid.begin(), valid.end(), mime) == valid.end()) {
            std::string list;
            for (auto v : valid) list += (list.empty() ? "" : ", ") + std::string(v);
            ctx.report.error(r.at("source"), "image " + std::to_string(*source) + " is " + mime +
                                                 "; this texture source must be " + list);
        }
    };
    check_source(t, {"image/jpeg", "image/png"});
    static const std::pair<const char*, const char*> sources[] = {
        {"EXT_texture_webp", "image/webp"}, {"KHR_texture_basisu", "image/ktx2"}, {"EXT_texture_avif", "image/avif"}};
    for (const auto& [name, mime] : sources) {
        const Json* e = extension_object(t, name);
        if (!e || !ctx.uses(name)) continue;
        ObjectReader r(ctx, *e, child_path(t.at("extensions"), name));
        r.known_members({"source"});
        check_source(r, {mime});
    }
}

void check_sampler(Context& ctx, const Json& obj, const std::string& path) {
    ObjectReader s(ctx, obj, path);
    s.known_members({"magFilter", "minFilter", "wrapS", "wrapT", "name"});
    s.extensions(Kind::sampler);
    s.string("name", false);
    s.int_enumeration("magFilter", false, {9728, 9729}, false);
    s.int_enumeration("minFilter", false, {9728, 9729, 9984, 9985, 9986, 9987}, false);
    s.int_enumeration("wrapS", false, {33071, 33648, 10497}, false);
    s.int_enumeration("wrapT", false, {33071, 33648, 10497}, false);
}

} // namespace

void check_materials_and_textures(Context& ctx) {
    for (std::size_t i = 0; i < ctx.size("samplers"); ++i)
        if (const Json* o = ctx.item("samplers", i)) check_sampler(ctx, *o, child_path("samplers", i));
    for (std::size_t i = 0; i < ctx.size("textures"); ++i)
        if (const Json* o = ctx.item("textures", i)) check_texture(ctx, *o, child_path("textures", i));
    for (std::size_t i = 0; i < ctx.size("materials"); ++i)
        if (const Json* o = ctx.item("materials", i)) check_material(ctx, *o, child_path("materials", i));
}

} // namespace pm::detail::gltf
