#include "scene_report.hpp"

#include <cstdio>

namespace pm::cli {

void print_scene(const Scene& scene) {
    std::fprintf(stderr, "scene: %zu triangles, %zu materials, %zu lights, %zu cameras%s\n", scene.triangle_count(),
                 scene.materials().size(), scene.lights().size(), scene.cameras().size(),
                 scene.default_light() ? " (the default light: the scene has none)" : "");
    for (const std::string& w : scene.warnings()) std::fprintf(stderr, "warning: %s\n", w.c_str());
}

void print_lights(const Scene& scene) {
    std::fprintf(stderr, "lights:\n");
    for (const Light& l : scene.lights())
        std::fprintf(stderr, "  %-28s %-11s power %.4g %.4g %.4g W\n", l.name.c_str(), to_string(l.type).c_str(),
                     l.power.x, l.power.y, l.power.z);
}

void print_materials(const Scene& scene) {
    std::fprintf(stderr, "materials:\n");
    auto rgb = [](const glm::vec3& v) {
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.3f %.3f %.3f", v.x, v.y, v.z);
        return std::string(buf);
    };
    std::size_t i = 0;
    for (const Material& m : scene.materials()) {
        const std::string name = m.name.empty() ? "material " + std::to_string(i) : m.name;
        std::fprintf(stderr, "  %s\n    d %s  s %s  t %s\n", name.c_str(), rgb(m.nominal.d).c_str(),
                     rgb(m.nominal.s).c_str(), rgb(m.nominal.t).c_str());
        std::fprintf(stderr, "    roughness %.3f  metallic %.3f  base colour %s  ior %.3f  transmission %.3f  %s%s\n",
                     m.roughness, m.metallic, rgb(m.base_color).c_str(), m.ior, m.transmission,
                     m.thin_walled ? "thin-walled" : "solid", m.double_sided ? "  double-sided" : "");
        if (m.is_emissive()) std::fprintf(stderr, "    emission %s W/(sr m^2)\n", rgb(m.emission).c_str());
        ++i;
    }
}

void print_textures(const Scene& scene) {
    const std::vector<TextureInfo>& textures = scene.textures();
    std::size_t texels = 0;
    for (const TextureInfo& t : textures) texels += std::size_t(t.width) * std::size_t(t.height);
    std::fprintf(stderr, "textures: %zu decoded, %.3g Mtexels\n", textures.size(), double(texels) * 1e-6);
    static const char* const kChannels[] = {"?", "grey", "grey+alpha", "RGB", "RGBA"};
    for (std::size_t i = 0; i < textures.size(); ++i) {
        const TextureInfo& t = textures[i];
        std::fprintf(stderr, "  %zu: textures[%d] images[%d]  %dx%d  %s %d-bit %s  %s\n", i, t.gltf_texture,
                     t.gltf_image, t.width, t.height, t.format.c_str(), t.bits,
                     kChannels[t.channels >= 1 && t.channels <= 4 ? t.channels : 0], t.srgb ? "sRGB" : "linear");
        for (const std::string& u : t.used_by) std::fprintf(stderr, "      %s\n", u.c_str());
    }
}

void print_effects(const Effects& fx) {
    std::fprintf(stderr, "effects:\n");
    for (const EffectInfo& e : kEffects) {
        const EffectDecision& d = fx.*e.decision;
        std::fprintf(stderr, "  %-19s %-3s  %s\n", std::string(e.name).c_str(), d.enabled ? "yes" : "no",
                     d.reason.c_str());
    }
}

} // namespace pm::cli
