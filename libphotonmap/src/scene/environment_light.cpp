#include "environment_light.hpp"

#include "../image/hdr_image.hpp"
#include <photonmap/error.hpp>

#include <fstream>
#include <iterator>
#include <sstream>

namespace pm::detail {

namespace {

std::vector<unsigned char> read_file(const std::filesystem::path& file) {
    std::ifstream in(file, std::ios::binary);
    if (!in) throw SceneError("environment image " + file.string() + ": cannot open file");
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string describe(const glm::vec3& v) {
    std::ostringstream o;
    o << v.x << "," << v.y << "," << v.z;
    return o.str();
}

// element: where the environment was named (the glTF's extras member, or the load options).
// max_bytes: what the texture budget leaves for the image (0: no budget).
std::shared_ptr<const EnvironmentMap> make_map(const Environment& env, const std::string& source,
                                               const std::string& element, std::size_t max_bytes) {
    for (int c = 0; c < 3; ++c)
        if (!std::isfinite(env.radiance[c]) || env.radiance[c] < 0.0f)
            throw SceneError(source + ": environment radiance must be finite and >= 0, got " + describe(env.radiance),
                             ErrorLocation{source, element});
    if (!env.has_image()) return std::make_shared<const EnvironmentMap>(env.radiance);
    const std::string name = env.image_file.empty() ? source + " (embedded environment image)" : env.image_file.string();
    try {
        const std::vector<unsigned char> bytes = env.image_file.empty() ? env.image_bytes : read_file(env.image_file);
        return std::make_shared<const EnvironmentMap>(decode_hdr_image(bytes, name, max_bytes), env.radiance, name);
    } catch (const TextureBudgetError& e) {
        throw TextureBudgetError(std::string("environment image ") + e.what() + " (" + element + ")",
                                 ErrorLocation{source, element});
    } catch (const ImageError& e) {
        throw SceneError(std::string("environment image ") + e.what() + " (" + element + ")", ErrorLocation{source, element});
    }
}

} // namespace

void attach_environment(SceneData& d, const LoadOptions& options) {
    d.allow_default_light = options.default_light;
    // The environment image shares the texture budget with the textures
    // decoded before it (a spent budget leaves it one byte: any image fails).
    std::size_t max_bytes = 0;
    if (options.max_texture_bytes > 0) {
        const std::size_t used = texture_bytes(d.textures);
        max_bytes = used < options.max_texture_bytes ? options.max_texture_bytes - used : 1;
    }
    if (options.environment)
        d.environment = make_map(*options.environment, options.source_name, "LoadOptions::environment", max_bytes);
    else if (d.gltf_environment)
        d.environment = make_map(*d.gltf_environment, options.source_name, d.gltf_environment_element, max_bytes);
}

void add_environment_light(SceneData& d) {
    if (!d.environment && d.lights.empty() && d.allow_default_light) {
        d.environment = std::make_shared<const EnvironmentMap>(glm::vec3(kDefaultEnvironmentRadiance));
        d.default_light = true;
        d.warnings.push_back("the scene has no lights: added the default light, a uniform white environment of "
                             "radiance 1 (off: --no-default-light, LoadOptions::default_light = false, "
                             "default_light=false)");
    }
    if (!d.environment) return;
    Light l;
    l.type = LightType::environment;
    l.name = d.default_light ? "default light (uniform white environment)"
             : d.environment->is_constant()
                 ? "environment (constant)"
                 : "environment " + d.environment->name() + " (" + std::to_string(d.environment->width()) + "x" +
                       std::to_string(d.environment->height()) + ")";
    l.intensity = d.environment->factor();
    d.lights.push_back(l);
    d.area_samplers.resize(d.lights.size()); // parallel to lights; none for the environment
}

glm::vec3 environment_radiance(const SceneData& scene, const glm::vec3& dir) {
    return scene.environment ? scene.environment->radiance(dir) : glm::vec3(0.0f);
}

} // namespace pm::detail
