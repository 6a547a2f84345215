#pragma once
// An immutable scene: triangle meshes in world space, materials, lights,
// cameras, the BVH over them and the analysis of which effects it calls for.
#include <photonmap/camera.hpp>
#include <photonmap/effects.hpp>
#include <photonmap/environment.hpp>
#include <photonmap/json_scan.hpp>
#include <photonmap/light.hpp>
#include <photonmap/material.hpp>
#include <photonmap/texture_info.hpp>

#include <glm/vec3.hpp>
#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace pm {

namespace detail { struct SceneData; }
class GltfInput;

struct Bounds {
    glm::vec3 lo{0.0f};
    glm::vec3 hi{0.0f};
    float diagonal() const;
    glm::vec3 center() const;
};

struct LoadOptions {
    // A glTF may name buffers in files beside it. The service turns this off:
    // then any uri that is not a data: URI is refused with a SceneError.
    bool allow_external_files = true;
    // Name used in error messages for in-memory input.
    std::string source_name = "<memory>";
    // An environment light around the scene (environment.hpp). It overrides
    // one named inside the glTF (scene extras "photonmap_environment").
    std::optional<Environment> environment;
    // A scene with no light at all (no punctual light, no emissive surface,
    // no environment) gets the default light, a uniform white environment
    // (kDefaultEnvironmentRadiance), with a warning. False: it stays black.
    bool default_light = true;
    // Limits of the JSON text, checked by one scan before it is parsed
    // (JsonLimitError past them). photonmapd passes its --max-json-* flags.
    JsonLimits json;
    // Bytes the scene's decoded images may hold: the textures' mip pyramids
    // (RGBA floats, one per image and colour space) and the environment
    // image. Each image is checked from its header before it is decoded; past
    // the budget the load throws TextureBudgetError naming it. 0: no budget.
    // photonmapd passes its --max-texture-bytes.
    std::size_t max_texture_bytes = 0;
};

class Scene {
public:
    // Throws SceneError naming the file and element on bad input.
    static std::shared_ptr<const Scene> load(const std::filesystem::path& file,
                                             const LoadOptions& options = {});
    // GLB or glTF JSON bytes. External files are resolved relative to base_dir
    // only when options.allow_external_files is true.
    static std::shared_ptr<const Scene> load_from_memory(std::span<const unsigned char> bytes,
                                                         const LoadOptions& options,
                                                         const std::filesystem::path& base_dir = {});
    // An input GltfInput::read parsed (with the same options): validated and
    // built without parsing its JSON again.
    static std::shared_ptr<const Scene> load(GltfInput&& input, const LoadOptions& options,
                                             const std::filesystem::path& base_dir = {});

    explicit Scene(std::unique_ptr<detail::SceneData> data);
    ~Scene();
    Scene(const Scene&) = delete;
    Scene& operator=(const Scene&) = delete;

    const std::vector<Camera>& cameras() const;
    // Camera i of the file; with no camera in the file, index 0 is a default
    // camera framing the scene. Throws SettingsError when out of range.
    Camera camera(std::size_t index = 0) const;
    const std::vector<Material>& materials() const;
    const std::vector<Light>& lights() const;
    // The textures (one per glTF texture and colour space; those naming the
    // same image in the same colour space share its decoded pyramid), with their users.
    const std::vector<TextureInfo>& textures() const;
    const Effects& effects() const;
    const Bounds& bounds() const;
    std::size_t triangle_count() const;
    // Bytes held: geometry plus the BVH.
    std::size_t bytes() const;
    // True when the scene had no light and got the default light (LoadOptions).
    bool default_light() const;
    // Non-fatal findings of the loader (clamped materials, ignored textures, ...).
    const std::vector<std::string>& warnings() const;

    const detail::SceneData& data() const { return *m_data; }

private:
    std::unique_ptr<detail::SceneData> m_data;
};

} // namespace pm
