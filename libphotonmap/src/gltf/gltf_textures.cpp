#include "gltf_textures.hpp"

#include "../shading/nominal_dst.hpp"

#include <tiny_gltf.h>

#include <stb_image.h>

#include <photonmap/error.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <memory>

namespace pm::detail {

namespace {

// Past this many texels an image is not decoded (its factor alone applies):
// 16 bytes per texel plus the pyramid would be over a gigabyte.
constexpr long long kMaxTexels = 1ll << 26;

const tinygltf::Value* member(const tinygltf::Value& obj, const char* key) {
    if (!obj.IsObject() || !obj.Has(key)) return nullptr;
    return &obj.Get(key);
}

double number_or(const tinygltf::Value* v, double fallback) {
    return v && v->IsNumber() ? v->GetNumberAsDouble() : fallback;
}

glm::vec2 vec2_or(const tinygltf::Value* v, glm::vec2 fallback) {
    if (!v || !v->IsArray() || v->ArrayLen() < 2) return fallback;
    return {float(number_or(&v->Get(0), fallback.x)), float(number_or(&v->Get(1), fallback.y))};
}

Wrap wrap_mode(int gl) {
    if (gl == TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE) return Wrap::clamp;
    if (gl == TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT) return Wrap::mirror;
    return Wrap::repeat;
}

TextureSampler sampler_of(const tinygltf::Model& model, int index) {
    TextureSampler s;
    if (index < 0 || std::size_t(index) >= model.samplers.size()) return s;
    const tinygltf::Sampler& src = model.samplers[std::size_t(index)];
    s.wrap_s = wrap_mode(src.wrapS);
    s.wrap_t = wrap_mode(src.wrapT);
    s.nearest_mag = src.magFilter == TINYGLTF_TEXTURE_FILTER_NEAREST;
    const int min = src.minFilter;
    s.nearest_min = min == TINYGLTF_TEXTURE_FILTER_NEAREST || min == TINYGLTF_TEXTURE_FILTER_NEAREST_MIPMAP_NEAREST ||
                    min == TINYGLTF_TEXTURE_FILTER_NEAREST_MIPMAP_LINEAR;
    s.mipmaps = !(min == TINYGLTF_TEXTURE_FILTER_NEAREST || min == TINYGLTF_TEXTURE_FILTER_LINEAR);
    return s;
}

// What the bytes are, whatever the mimeType says (a bufferView image may have none).
std::string image_format(const std::vector<unsigned char>& b) {
    if (b.size() >= 4 && b[0] == 0x89 && b[1] == 'P' && b[2] == 'N' && b[3] == 'G') return "PNG";
    if (b.size() >= 2 && b[0] == 0xFF && b[1] == 0xD8) return "JPEG";
    return "image";
}

// The size the header declares, without decoding; false (with `why`) when
// the bytes are no image stb_image reads.
bool read_header(const std::vector<unsigned char>& bytes, int& w, int& h, int& channels, int& bits, std::string& why) {
    if (bytes.empty()) {
        why = "no image data";
        return false;
    }
    if (bytes.size() > std::size_t(INT32_MAX)) {
        why = "image data larger than 2 GiB";
        return false;
    }
    const int len = int(bytes.size());
    int comp = 0;
    if (!stbi_info_from_memory(bytes.data(), len, &w, &h, &comp) || w <= 0 || h <= 0) {
        why = std::string("cannot decode: ") + (stbi_failure_reason() ? stbi_failure_reason() : "unknown format");
        return false;
    }
    channels = comp;
    bits = stbi_is_16_bit_from_memory(bytes.data(), len) ? 16 : 8;
    return true;
}

// Bytes of the mip pyramid Texture builds over w x h RGBA float texels.
std::size_t pyramid_bytes(long long w, long long h) {
    std::size_t n = 0;
    while (true) {
        n += std::size_t(w) * std::size_t(h) * sizeof(glm::vec4);
        if (w <= 1 && h <= 1) return n;
        w = std::max(1ll, w / 2);
        h = std::max(1ll, h / 2);
    }
}

std::string mib(std::size_t bytes) { return std::to_string((bytes + (1u << 20) - 1) >> 20) + " MiB"; }

// stb_image's RGBA pixels (8 or 16 bits a channel), or null with `why` set
// when it fails (a header that lies about its size fails here).
std::shared_ptr<void> decode_pixels(const std::vector<unsigned char>& bytes, int bits, int w, int h,
                                    std::string& why) {
    const int len = int(bytes.size());
    int dw = 0, dh = 0, comp = 0;
    void* px = bits == 16 ? static_cast<void*>(stbi_load_16_from_memory(bytes.data(), len, &dw, &dh, &comp, 4))
                          : static_cast<void*>(stbi_load_from_memory(bytes.data(), len, &dw, &dh, &comp, 4));
    std::shared_ptr<void> out(px, [](void* p) { stbi_image_free(p); });
    if (!px || dw != w || dh != h) {
        why = std::string("cannot decode: ") + (stbi_failure_reason() ? stbi_failure_reason() : "");
        return nullptr;
    }
    return out;
}

// RGBA in [0, 1] from the pixels, w x h: allocated only once the decoder has
// succeeded.
std::vector<glm::vec4> to_texels(const void* px, int bits, int w, int h) {
    std::vector<glm::vec4> out(std::size_t(w) * std::size_t(h));
    if (bits == 16) {
        const auto* p = static_cast<const stbi_us*>(px);
        for (std::size_t i = 0; i < out.size(); ++i)
            for (int c = 0; c < 4; ++c) out[i][c] = float(p[4 * i + std::size_t(c)]) / 65535.0f;
    } else {
        const auto* p = static_cast<const stbi_uc*>(px);
        for (std::size_t i = 0; i < out.size(); ++i)
            for (int c = 0; c < 4; ++c) out[i][c] = float(p[4 * i + std::size_t(c)]) / 255.0f;
    }
    return out;
}

} // namespace

void widen_nominal_for_textures(Material& m, const MaterialTextures& t) {
    if (!t.metallic_roughness.valid() && !t.transmission.valid()) return;
    const ShadingParams base = params_from_factors(m);
    for (const float metallic : {0.0f, base.metallic})
        for (const float transmission : {0.0f, base.transmission}) {
            ShadingParams p = base;
            p.metallic = t.metallic_roughness.valid() ? metallic : base.metallic;
            p.transmission = t.transmission.valid() ? transmission : base.transmission;
            const Material::Nominal n = nominal_dst(p);
            m.nominal.d = glm::max(m.nominal.d, n.d);
            m.nominal.s = glm::max(m.nominal.s, n.s);
            m.nominal.t = glm::max(m.nominal.t, n.t);
        }
}

GltfTextures::GltfTextures(const tinygltf::Model& model, const std::vector<std::vector<unsigned char>>& images,
                           const std::vector<std::string>& mime, SceneData& out, std::size_t max_bytes)
    : m_model(model), m_images(images), m_mime(mime), m_out(out), m_max_bytes(max_bytes) {}

std::shared_ptr<const std::vector<TextureLevel>> GltfTextures::pyramid(int source, bool srgb, const std::string& iw,
                                                                       TextureInfo& info, std::string& why) {
    const auto key = std::make_pair(source, srgb);
    if (const auto it = m_pyramids.find(key); it != m_pyramids.end()) {
        info = it->second.info;
        why = it->second.why;
        return it->second.levels;
    }
    Built& built = m_pyramids[key];
    const std::vector<unsigned char>& bytes = m_images[std::size_t(source)];
    int w = 0, h = 0, channels = 4, bits = 8;
    if (!read_header(bytes, w, h, channels, bits, built.why)) {
        why = built.why;
        return nullptr;
    }
    built.info.gltf_image = source;
    built.info.width = w;
    built.info.height = h;
    built.info.format = image_format(bytes);
    built.info.bits = bits;
    built.info.channels = channels;
    info = built.info;
    // The budget first, from the header alone: nothing is decoded past it.
    const std::size_t cost = pyramid_bytes(w, h);
    if (m_max_bytes > 0 && cost > m_max_bytes - std::min(m_used, m_max_bytes)) {
        m_pyramids.erase(key);
        const std::string image = "images[" + std::to_string(source) + "]";
        throw TextureBudgetError(iw + ": " + std::to_string(w) + "x" + std::to_string(h) + " texels decode to " +
                                     mib(cost) + " with their mip levels" +
                                     (m_used > 0 ? " (after " + mib(m_used) + " of other textures)" : "") +
                                     ", over the scene's texture budget of " + mib(m_max_bytes),
                                 ErrorLocation{"", image});
    }
    if ((long long)w * h > kMaxTexels) {
        built.why = std::to_string(w) + "x" + std::to_string(h) + " texels is more than the limit of " +
                    std::to_string(kMaxTexels);
        why = built.why;
        return nullptr;
    }
    // Decoded once per image: the other colour space reuses the pixels.
    Pixels& pixels = m_pixels[source];
    if (!pixels.data && pixels.why.empty()) pixels.data = decode_pixels(bytes, bits, w, h, pixels.why);
    if (!pixels.data) {
        built.why = why = pixels.why;
        return nullptr;
    }
    built.levels = Texture::build_levels(w, h, to_texels(pixels.data.get(), bits, w, h), srgb);
    m_used += cost;
    return built.levels;
}

int GltfTextures::decoded(int texture, bool srgb, const std::string& where) {
    const auto key = std::make_pair(texture, srgb);
    if (const auto it = m_cache.find(key); it != m_cache.end()) return it->second;
    int& slot = m_cache[key];
    slot = -1;
    const std::string tw = where + ": texture " + std::to_string(texture);
    if (texture < 0 || std::size_t(texture) >= m_model.textures.size()) {
        m_out.warnings.push_back(tw + " out of range; ignored");
        return -1;
    }
    const tinygltf::Texture& tex = m_model.textures[std::size_t(texture)];
    const int source = tex.source;
    if (source < 0 || std::size_t(source) >= m_images.size()) {
        // KHR_texture_basisu / EXT_texture_webp name their image in an extension.
        m_out.warnings.push_back(tw + ": no PNG/JPEG source (KTX2, WebP and AVIF are not decoded); factor only");
        return -1;
    }
    const std::string iw = tw + ": images[" + std::to_string(source) + "]";
    const std::string& type = source < int(m_mime.size()) ? m_mime[std::size_t(source)] : std::string();
    if (!type.empty() && type != "image/png" && type != "image/jpeg") {
        m_out.warnings.push_back(iw + ": " + type + " is not decoded (PNG and JPEG are); factor only");
        return -1;
    }
    TextureInfo info;
    std::string why;
    const std::shared_ptr<const std::vector<TextureLevel>> levels = pyramid(source, srgb, iw, info, why);
    if (!levels) {
        m_out.warnings.push_back(iw + ": " + why + "; factor only");
        return -1;
    }
    m_out.textures.emplace_back(levels, sampler_of(m_model, tex.sampler));
    info.gltf_texture = texture;
    info.srgb = srgb;
    m_out.texture_info.push_back(std::move(info));
    slot = int(m_out.textures.size() - 1);
    return slot;
}

TextureRef GltfTextures::ref(int texture, int texcoord, const void* extensions, bool srgb, const std::string& where) {
    TextureRef r;
    if (texture < 0) return r;
    r.texture = decoded(texture, srgb, where);
    r.texcoord = texcoord;
    const auto& ext = *static_cast<const tinygltf::ExtensionMap*>(extensions);
    if (const auto it = ext.find("KHR_texture_transform"); it != ext.end()) {
        const tinygltf::Value& t = it->second;
        r.transform = texture_transform(vec2_or(member(t, "offset"), glm::vec2(0.0f)),
                                        float(number_or(member(t, "rotation"), 0.0)),
                                        vec2_or(member(t, "scale"), glm::vec2(1.0f)));
        if (const tinygltf::Value* tc = member(t, "texCoord"); tc && tc->IsNumber()) r.texcoord = int(tc->GetNumberAsDouble());
    }
    if (r.texcoord < 0 || r.texcoord > 1) {
        m_out.warnings.push_back(where + ": TEXCOORD_" + std::to_string(r.texcoord) +
                                 " is not supported (0 and 1 are); texture ignored");
        r.texture = -1;
    }
    if (r.valid())
        m_out.texture_info[std::size_t(r.texture)].used_by.push_back(where + " (TEXCOORD_" +
                                                                    std::to_string(r.texcoord) + ")");
    return r;
}

MaterialTextures GltfTextures::material(const tinygltf::Material& src, const std::string& where) {
    MaterialTextures m;
    const auto& pbr = src.pbrMetallicRoughness;
    m.base_alpha = pbr.baseColorFactor.size() >= 4 ? float(pbr.baseColorFactor[3]) : 1.0f;
    m.base_color = ref(pbr.baseColorTexture.index, pbr.baseColorTexture.texCoord, &pbr.baseColorTexture.extensions,
                       true, where + " baseColorTexture");
    m.metallic_roughness = ref(pbr.metallicRoughnessTexture.index, pbr.metallicRoughnessTexture.texCoord,
                               &pbr.metallicRoughnessTexture.extensions, false, where + " metallicRoughnessTexture");
    m.normal = ref(src.normalTexture.index, src.normalTexture.texCoord, &src.normalTexture.extensions, false,
                   where + " normalTexture");
    m.normal.scale = float(src.normalTexture.scale);
    m.emissive = ref(src.emissiveTexture.index, src.emissiveTexture.texCoord, &src.emissiveTexture.extensions, true,
                     where + " emissiveTexture");
    // Extension textures are plain JSON values inside the material's extensions.
    auto ext_ref = [&](const char* extension, const char* key, bool srgb) {
        const auto it = src.extensions.find(extension);
        if (it == src.extensions.end()) return TextureRef{};
        const tinygltf::Value* info = member(it->second, key);
        if (!info || !info->IsObject()) return TextureRef{};
        tinygltf::ExtensionMap nested;
        if (const tinygltf::Value* e = member(*info, "extensions"); e && e->IsObject())
            for (const std::string& k : e->Keys()) nested[k] = e->Get(k);
        return ref(int(number_or(member(*info, "index"), -1.0)), int(number_or(member(*info, "texCoord"), 0.0)),
                   &nested, srgb, where + " " + extension + "." + key);
    };
    m.transmission = ext_ref("KHR_materials_transmission", "transmissionTexture", false);
    m.specular = ext_ref("KHR_materials_specular", "specularTexture", false);
    m.specular_color = ext_ref("KHR_materials_specular", "specularColorTexture", true);
    if (src.alphaMode == "MASK") {
        m.alpha_mode = AlphaMode::mask;
        m.alpha_cutoff = float(src.alphaCutoff);
    } else if (src.alphaMode == "BLEND") {
        m.alpha_mode = AlphaMode::blend;
    }
    // occlusionTexture is deliberately not read: global illumination computes occlusion (README).
    return m;
}

} // namespace pm::detail
