#include "texture.hpp"

#include <algorithm>
#include <cmath>

namespace pm::detail {

float srgb_to_linear(float c) {
    return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

glm::mat3x2 texture_transform(glm::vec2 offset, float rotation, glm::vec2 scale) {
    const float c = std::cos(rotation), s = std::sin(rotation);
    // translation * rotation * scale, rotation with columns (c, -s), (s, c):
    // u' = c u + s v, v' = -s u + c v. This is the direction the Khronos
    // TextureTransformTest model marks as correct (its arrow reaches the green
    // marker; the opposite sign reaches the red one) and three.js applies.
    glm::mat3x2 m;
    m[0] = glm::vec2(c, -s) * scale.x;
    m[1] = glm::vec2(s, c) * scale.y;
    m[2] = offset;
    return m;
}

namespace {

// Box-filtered half-size level; odd sizes fold their last row/column in.
TextureLevel downsample(const TextureLevel& src) {
    TextureLevel dst;
    dst.width = std::max(1, src.width / 2);
    dst.height = std::max(1, src.height / 2);
    dst.texels.assign(std::size_t(dst.width) * std::size_t(dst.height), glm::vec4(0.0f));
    const float fx = float(src.width) / float(dst.width), fy = float(src.height) / float(dst.height);
    for (int y = 0; y < dst.height; ++y) {
        const int y0 = int(std::floor(y * fy)), y1 = std::max(y0 + 1, int(std::floor((y + 1) * fy)));
        for (int x = 0; x < dst.width; ++x) {
            const int x0 = int(std::floor(x * fx)), x1 = std::max(x0 + 1, int(std::floor((x + 1) * fx)));
            glm::vec4 sum(0.0f);
            for (int yy = y0; yy < std::min(y1, src.height); ++yy)
                for (int xx = x0; xx < std::min(x1, src.width); ++xx)
                    sum += src.texels[std::size_t(yy) * std::size_t(src.width) + std::size_t(xx)];
            const int n = (std::min(y1, src.height) - y0) * (std::min(x1, src.width) - x0);
            dst.texels[std::size_t(y) * std::size_t(dst.width) + std::size_t(x)] = sum / float(std::max(n, 1));
        }
    }
    return dst;
}

int wrap(int i, int n, Wrap mode) {
    switch (mode) {
    case Wrap::clamp: return std::clamp(i, 0, n - 1);
    case Wrap::mirror: {
        const int period = 2 * n;
        int k = i % period;
        if (k < 0) k += period;
        return k < n ? k : period - 1 - k;
    }
    case Wrap::repeat:
    default: {
        int k = i % n;
        return k < 0 ? k + n : k;
    }
    }
}

} // namespace

std::shared_ptr<const std::vector<TextureLevel>> Texture::build_levels(int width, int height,
                                                                      std::vector<glm::vec4> rgba, bool srgb) {
    if (srgb)
        for (glm::vec4& t : rgba)
            for (int c = 0; c < 3; ++c) t[c] = srgb_to_linear(t[c]);
    auto levels = std::make_shared<std::vector<TextureLevel>>();
    levels->push_back(TextureLevel{width, height, std::move(rgba)});
    // The whole pyramid is built even without mip-mapping: mean() uses its top.
    while (levels->back().width > 1 || levels->back().height > 1) levels->push_back(downsample(levels->back()));
    return levels;
}

Texture::Texture(int width, int height, std::vector<glm::vec4> rgba, bool srgb, const TextureSampler& sampler)
    : m_levels(build_levels(width, height, std::move(rgba), srgb)), m_sampler(sampler) {}

Texture::Texture(std::shared_ptr<const std::vector<TextureLevel>> levels, const TextureSampler& sampler)
    : m_levels(std::move(levels)), m_sampler(sampler) {}

std::size_t Texture::bytes() const {
    std::size_t n = 0;
    for (const TextureLevel& l : *m_levels) n += l.texels.size() * sizeof(glm::vec4);
    return n;
}

std::size_t texture_bytes(const std::vector<Texture>& textures) {
    std::size_t n = 0;
    std::vector<const void*> seen;
    for (const Texture& t : textures) {
        if (std::find(seen.begin(), seen.end(), t.pyramid_id()) != seen.end()) continue;
        seen.push_back(t.pyramid_id());
        n += t.bytes();
    }
    return n;
}

glm::vec4 Texture::fetch(const TextureLevel& level, int x, int y) const {
    x = wrap(x, level.width, m_sampler.wrap_s);
    y = wrap(y, level.height, m_sampler.wrap_t);
    return level.texels[std::size_t(y) * std::size_t(level.width) + std::size_t(x)];
}

glm::vec4 Texture::nearest(const TextureLevel& level, glm::vec2 uv) const {
    return fetch(level, int(std::floor(uv.x * float(level.width))), int(std::floor(uv.y * float(level.height))));
}

glm::vec4 Texture::bilinear(const TextureLevel& level, glm::vec2 uv) const {
    const float x = uv.x * float(level.width) - 0.5f, y = uv.y * float(level.height) - 0.5f;
    const float fx = std::floor(x), fy = std::floor(y);
    const int x0 = int(fx), y0 = int(fy);
    const float tx = x - fx, ty = y - fy;
    const glm::vec4 a = fetch(level, x0, y0), b = fetch(level, x0 + 1, y0);
    const glm::vec4 c = fetch(level, x0, y0 + 1), d = fetch(level, x0 + 1, y0 + 1);
    return (a * (1.0f - tx) + b * tx) * (1.0f - ty) + (c * (1.0f - tx) + d * tx) * ty;
}

glm::vec4 Texture::sample(glm::vec2 uv, float lod) const {
    if (!std::isfinite(uv.x) || !std::isfinite(uv.y)) return mean();
    // Keep uv small before scaling to texels: repeat and mirror are periodic
    // in 2, clamp is constant outside [0, 1].
    auto reduce = [](float v, Wrap mode) {
        return mode == Wrap::clamp ? std::clamp(v, -1.0f, 2.0f) : v - 2.0f * std::floor(v * 0.5f);
    };
    uv = {reduce(uv.x, m_sampler.wrap_s), reduce(uv.y, m_sampler.wrap_t)};
    const bool minified = lod > 0.0f;
    if (!minified || !m_sampler.mipmaps) {
        const bool use_nearest = minified ? m_sampler.nearest_min : m_sampler.nearest_mag;
        return use_nearest ? nearest(m_levels->front(), uv) : bilinear(m_levels->front(), uv);
    }
    // Trilinear between the two levels around lod (nearest within a level when asked).
    const float top = float(m_levels->size() - 1);
    const float l = std::min(lod, top);
    const int l0 = int(std::floor(l));
    const int l1 = std::min(l0 + 1, int(top));
    const float t = l - float(l0);
    auto at = [&](int level) {
        return m_sampler.nearest_min ? nearest((*m_levels)[std::size_t(level)], uv)
                                     : bilinear((*m_levels)[std::size_t(level)], uv);
    };
    const glm::vec4 a = at(l0);
    return t > 0.0f && l1 != l0 ? a * (1.0f - t) + at(l1) * t : a;
}

} // namespace pm::detail
