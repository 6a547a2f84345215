#pragma once
// glTF textures for the scene: each material's textureInfos (index, texCoord,
// KHR_texture_transform, samplers) and the images they use, decoded once per
// (texture, colour space) with stb_image. PNG and JPEG at 8 and 16 bits are
// decoded; other formats (KTX2, WebP, AVIF) leave the factor alone with a
// warning naming the image.
#include "../scene/scene_data.hpp"

#include <map>
#include <string>
#include <tuple>
#include <vector>

namespace tinygltf { class Model; struct Material; }

namespace pm::detail {

// Material::nominal decides which lobes a hit evaluates at all. Textures only
// scale factors down, so a metallicRoughness or transmission texture can turn
// a metal or glass factor into a dielectric, diffuse texel: the nominal d/s/t
// become the per-channel maximum over metallic and transmission in [0, factor].
void widen_nominal_for_textures(Material& m, const MaterialTextures& t);

class GltfTextures {
public:
    // `images` and `mime` are the validator's encoded bytes per images[i].
    GltfTextures(const tinygltf::Model& model, const std::vector<std::vector<unsigned char>>& images,
                 const std::vector<std::string>& mime, SceneData& out);

    // The texture bindings and alpha mode of one material; decodes what it uses.
    MaterialTextures material(const tinygltf::Material& material, const std::string& where);

private:
    TextureRef ref(int texture, int texcoord, const void* extensions, bool srgb, const std::string& where);
    int decoded(int texture, bool srgb, const std::string& where);

    const tinygltf::Model& m_model;
    const std::vector<std::vector<unsigned char>>& m_images;
    const std::vector<std::string>& m_mime;
    SceneData& m_out;
    std::map<std::pair<int, bool>, int> m_cache; // (texture, srgb) -> index in out.textures, -1 = failed
};

} // namespace pm::detail
