#pragma once
// glTF textures for the scene: each material's textureInfos (index, texCoord,
// KHR_texture_transform, samplers) and the images they use. Each image is
// decoded once with stb_image (its pixels kept while the scene loads), and
// one mip pyramid is built per (image,
// colour space), shared by every glTF texture that names the image (each
// keeps its own sampler). PNG and JPEG at 8 and 16 bits are decoded; other
// formats (KTX2, WebP, AVIF) leave the factor alone with a warning naming the
// image.
//
// The pyramids' bytes count against a budget (LoadOptions::max_texture_bytes)
// before anything is decoded: the size comes from the image header, and an
// image past the budget is a TextureBudgetError naming it.
#include "../scene/scene_data.hpp"

#include <map>
#include <memory>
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
    // `max_bytes`: the texture budget (0: none).
    GltfTextures(const tinygltf::Model& model, const std::vector<std::vector<unsigned char>>& images,
                 const std::vector<std::string>& mime, SceneData& out, std::size_t max_bytes = 0);

    // The texture bindings and alpha mode of one material; decodes what it uses.
    MaterialTextures material(const tinygltf::Material& material, const std::string& where);

private:
    TextureRef ref(int texture, int texcoord, const void* extensions, bool srgb, const std::string& where);
    int decoded(int texture, bool srgb, const std::string& where);
    // The pyramid of images[source] in one colour space, decoded and built on
    // first use; null (with `why`) when the image cannot be decoded.
    std::shared_ptr<const std::vector<TextureLevel>> pyramid(int source, bool srgb, const std::string& where,
                                                             TextureInfo& info, std::string& why);

    const tinygltf::Model& m_model;
    const std::vector<std::vector<unsigned char>>& m_images;
    const std::vector<std::string>& m_mime;
    SceneData& m_out;
    std::size_t m_max_bytes = 0;
    std::size_t m_used = 0; // bytes of the pyramids built so far
    std::map<std::pair<int, bool>, int> m_cache; // (texture, srgb) -> index in out.textures, -1 = failed
    struct Built {
        std::shared_ptr<const std::vector<TextureLevel>> levels; // null: the image failed to decode
        TextureInfo info;                                        // width, height, format, bits, channels
        std::string why;
    };
    std::map<std::pair<int, bool>, Built> m_pyramids; // (image, srgb)
    struct Pixels {
        std::shared_ptr<void> data; // stb_image's RGBA; null: not decoded (yet, or `why`)
        std::string why;
    };
    std::map<int, Pixels> m_pixels; // per image, for the load's duration
};

} // namespace pm::detail
