#pragma once
// The loader's output and everything the passes read: world-space meshes,
// materials, lights (with their samplers), cameras, bounds and the BVH.
#include "../geometry/embree_scene.hpp"
#include "../geometry/triangle_mesh.hpp"
#include "../sampling/distribution.hpp"
#include "environment_map.hpp"
#include "../shading/texture.hpp"
#include <photonmap/scene.hpp>

#include <glm/vec3.hpp>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace pm::detail {

// Per area light: pick an emitting triangle with probability by its power
// (area x mean emitted radiance over the emissive texture; a tenth of the
// probability by area, so no triangle the mean underrates is never picked),
// so a small bright bulb on a large mesh gets the samples. Within a triangle
// points are uniform and the emission is the texture's value there.
struct AreaLightSampler {
    Distribution1D triangles;
    std::vector<float> area_over_pmf; // A_t / p_t: 1 / pdf by area of a point in triangle t
    glm::vec3 power_integral{0.0f};   // sum_t A_t mean_t(L): the light's emitted radiance x area
};

struct SceneData {
    std::string source;
    std::vector<TriangleMesh> meshes;
    std::vector<Material> materials;
    std::vector<MaterialTextures> material_textures; // parallel to materials
    std::vector<Texture> textures;                   // decoded (texture, colour space) pairs
    std::vector<TextureInfo> texture_info;           // parallel to textures: source, format, users
    std::vector<Light> lights;
    std::vector<AreaLightSampler> area_samplers; // parallel to lights (empty for non-area)
    std::vector<Camera> cameras;
    // Environment light (at most one, also listed in lights): from the load
    // options, else from the glTF (gltf_environment), else the default light.
    std::optional<Environment> gltf_environment;        // named by the glTF's scene extras
    std::string gltf_environment_element;               // its JSON path, for errors in its image
    std::shared_ptr<const EnvironmentMap> environment;
    bool allow_default_light = true;                     // LoadOptions::default_light
    bool default_light = false;                          // the default light was added
    std::vector<std::string> warnings;
    Bounds bounds;
    Effects effects;
    std::unique_ptr<EmbreeScene> bvh;
    std::size_t triangles = 0;
    std::size_t bytes = 0;
};

// Fills lights' power and area samplers, builds the BVH, analyses effects.
void finalize_scene(SceneData& data);

} // namespace pm::detail
