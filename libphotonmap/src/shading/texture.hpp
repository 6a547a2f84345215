#pragma once
// Decoded glTF textures and their sampling: linear RGBA texels in a mip
// pyramid, the glTF sampler's wrap and filter modes, KHR_texture_transform.
//
// Colour textures (baseColor, emissive, specularColor) are converted from
// sRGB to linear once, when the pyramid is built, so that filtering averages
// light, not encoded values. Data textures (metallicRoughness, normal,
// transmission, specular) stay as stored.
#include <glm/mat3x2.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <cstdint>
#include <memory>
#include <vector>

namespace pm::detail {

enum class Wrap : std::uint8_t { repeat, clamp, mirror };

struct TextureSampler {
    Wrap wrap_s = Wrap::repeat, wrap_t = Wrap::repeat;
    bool nearest_mag = false; // magFilter NEAREST
    bool nearest_min = false; // minFilter NEAREST or NEAREST_MIPMAP_*
    bool mipmaps = true;      // minFilter *_MIPMAP_* or undefined
};

struct TextureLevel {
    int width = 0, height = 0;
    std::vector<glm::vec4> texels; // row 0 = top of the image (glTF uv (0,0) is the top-left corner)
};

class Texture {
public:
    // `rgba` holds width*height texels in [0, 1]; `srgb` converts RGB to linear.
    Texture(int width, int height, std::vector<glm::vec4> rgba, bool srgb, const TextureSampler& sampler);
    // A pyramid build_levels made, shared with other textures of the same
    // image and colour space (each with its own sampler).
    Texture(std::shared_ptr<const std::vector<TextureLevel>> levels, const TextureSampler& sampler);
    // The mip pyramid of `rgba` (width*height texels in [0, 1]; `srgb`
    // converts RGB to linear), down to 1 x 1.
    static std::shared_ptr<const std::vector<TextureLevel>> build_levels(int width, int height,
                                                                         std::vector<glm::vec4> rgba, bool srgb);

    // Filtered value at uv; `lod` = log2 of the footprint in level-0 texels
    // (0 or less: the finest level).
    glm::vec4 sample(glm::vec2 uv, float lod) const;
    // Mean over the whole image (the top of the pyramid).
    glm::vec4 mean() const { return m_levels->back().texels.front(); }
    int width() const { return m_levels->front().width; }
    int height() const { return m_levels->front().height; }
    const TextureSampler& sampler() const { return m_sampler; }
    // Bytes of the pyramid (shared ones too: texture_bytes() counts each once).
    std::size_t bytes() const;
    const void* pyramid_id() const { return m_levels.get(); }

private:
    glm::vec4 fetch(const TextureLevel& level, int x, int y) const;
    glm::vec4 bilinear(const TextureLevel& level, glm::vec2 uv) const;
    glm::vec4 nearest(const TextureLevel& level, glm::vec2 uv) const;

    std::shared_ptr<const std::vector<TextureLevel>> m_levels;
    TextureSampler m_sampler;
};

// Bytes of the textures' pyramids, each shared pyramid once.
std::size_t texture_bytes(const std::vector<Texture>& textures);

float srgb_to_linear(float c);

// A textureInfo: which texture, which uv set and the KHR_texture_transform.
struct TextureRef {
    int texture = -1;                       // index into SceneData::textures, -1 = none
    int texcoord = 0;                       // TEXCOORD_n
    glm::mat3x2 transform{1.0f};            // uv' = transform * (uv, 1)
    float scale = 1.0f;                     // normalTexture.scale
    bool valid() const { return texture >= 0; }
    glm::vec2 apply(glm::vec2 uv) const { return transform * glm::vec3(uv, 1.0f); }
};

// KHR_texture_transform: translation * rotation * scale, rotation direction
// as the Khronos TextureTransformTest model checks it (texture.cpp).
glm::mat3x2 texture_transform(glm::vec2 offset, float rotation, glm::vec2 scale);

enum class AlphaMode : std::uint8_t { opaque, mask, blend };

// Everything about a material that varies over its surface.
struct MaterialTextures {
    TextureRef base_color, metallic_roughness, normal, emissive, transmission, specular, specular_color;
    float base_alpha = 1.0f;          // baseColorFactor[3]
    AlphaMode alpha_mode = AlphaMode::opaque;
    float alpha_cutoff = 0.5f;
    bool uses_vertex_color = true;    // COLOR_0 multiplies base colour whenever present
    bool any() const {
        return base_color.valid() || metallic_roughness.valid() || normal.valid() || emissive.valid() ||
               transmission.valid() || specular.valid() || specular_color.valid();
    }
};

} // namespace pm::detail
