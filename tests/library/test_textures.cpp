// Textures through the whole pipeline, against analytic answers: a Lambert
// quad facing an orthographic camera, lit head-on by a directional light of
// irradiance pi, has radiance = its linear base colour (f = c / pi, E = pi).
// The textures are generated here (PNG encoded by the builder).
#include "../support/direct_light_render.hpp"
#include "../support/gltf_builder.hpp"

#include <photonmap/photonmap.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <iostream>

namespace {

using pm::test::GltfBuilder;
using Json = nlohmann::json;

constexpr float kPi = 3.14159265358979f;
constexpr int kRes = 64; // pixels; the quad [-1, 1]^2 fills the frame exactly
constexpr int kBlocks = 4;

float srgb_to_linear(float c) { return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f); }

// A 4x4 texture, one texel per block, distinct colours per block.
std::vector<std::uint16_t> block_texels() {
    std::vector<std::uint16_t> t;
    for (int y = 0; y < kBlocks; ++y)
        for (int x = 0; x < kBlocks; ++x)
            t.insert(t.end(), {std::uint16_t(40 + 60 * x), std::uint16_t(30 + 70 * y), std::uint16_t(200 - 40 * x + 5 * y),
                               255});
    return t;
}
glm::vec3 block_linear(int x, int y) {
    const std::vector<std::uint16_t> t = block_texels();
    const std::size_t i = std::size_t(4 * (y * kBlocks + x));
    return {srgb_to_linear(t[i] / 255.0f), srgb_to_linear(t[i + 1] / 255.0f), srgb_to_linear(t[i + 2] / 255.0f)};
}

const Json kNearest = {{"magFilter", 9728}, {"minFilter", 9728}};

Json lambert_with(Json base_texture, Json extra = Json::object()) {
    Json m = {{"pbrMetallicRoughness",
               {{"baseColorFactor", {1, 1, 1, 1}}, {"metallicFactor", 0.0}, {"roughnessFactor", 1.0},
                {"baseColorTexture", std::move(base_texture)}}},
              {"doubleSided", true},
              {"extensions", {{"KHR_materials_specular", {{"specularFactor", 0.0}}}}}};
    m.update(extra, true);
    return m;
}

// The quad z = 0 over [-1, 1]^2 with uv (0,0) at its top-left corner; `uv1`
// optional, `uv_scale` stretches uv0.
void textured_quad(GltfBuilder& b, int material, float uv_scale = 1.0f, bool with_uv1 = false,
                   bool with_normals = false) {
    const std::vector<glm::vec3> p = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
    std::vector<float> uv = {0, 1, 1, 1, 1, 0, 0, 0};
    for (float& v : uv) v *= uv_scale;
    Json attrs;
    if (with_uv1) {
        attrs["TEXCOORD_0"] = b.float_accessor(std::vector<float>(8, 0.37f), 2); // wrong on purpose
        attrs["TEXCOORD_1"] = b.float_accessor(uv, 2);
    } else {
        attrs["TEXCOORD_0"] = b.float_accessor(uv, 2);
    }
    if (with_normals) attrs["NORMAL"] = b.float_accessor({0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1}, 3);
    b.mesh_with(p, {0, 1, 2, 0, 2, 3}, material, attrs);
}

// Camera at +Z looking down -Z at the quad; the light shines along -Z.
void head_on(GltfBuilder& b, float irradiance = kPi) {
    b.ortho_camera({0, 0, 2}, {0, 0, 0, 1}, 1.0f);
    if (irradiance > 0.0f) b.directional_light({0, 0, 0, 1}, irradiance);
}

// Uniform spp (no adaptive pass): the sample counts below are exact.
pm::Frame render(const pm::Scene& scene, int spp = 4) { return pm::test::render_without_maps(scene, kRes, spp); }
using pm::test::pixel;

glm::vec3 block(const pm::Image& img, int bx, int by, int n = kBlocks) {
    const int s = kRes / n;
    return pixel(img, bx * s + s / 2, by * s + s / 2);
}

void expect_near_rel(glm::vec3 got, glm::vec3 want, float tol, const std::string& what) {
    for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(got[c], want[c], tol * std::max(want[c], 0.02f)) << what << " channel " << c;
}

std::string at(int x, int y) { return "block (" + std::to_string(x) + ", " + std::to_string(y) + ")"; }

} // namespace

TEST(Textures, BaseColorBlocksAreTheLinearTexels) {
    for (int bits : {8, 16}) {
        GltfBuilder b;
        std::vector<std::uint16_t> t = block_texels();
        if (bits == 16)
            for (auto& v : t) v = std::uint16_t(v * 257); // the same values at 16 bits
        const int tex = b.png_texture(kBlocks, kBlocks, t, bits, kNearest);
        textured_quad(b, b.raw_material(lambert_with({{"index", tex}})));
        head_on(b);
        const auto scene = b.load();
        for (const auto& w : scene->warnings()) ADD_FAILURE() << "warning: " << w;
        const pm::Frame f = render(*scene);
        const pm::Image& img = f.layer(pm::Layer::combined);
        for (int y = 0; y < kBlocks; ++y)
            for (int x = 0; x < kBlocks; ++x)
                expect_near_rel(block(img, x, y), block_linear(x, y), 0.02f, at(x, y) + " " + std::to_string(bits) + " bit");
    }
}

TEST(Textures, FactorsAndVertexColoursMultiplyTheTexture) {
    GltfBuilder b;
    const int tex = b.png_texture(kBlocks, kBlocks, block_texels(), 8, kNearest);
    Json m = lambert_with({{"index", tex}});
    m["pbrMetallicRoughness"]["baseColorFactor"] = {0.5, 1.0, 0.25, 1.0};
    const int mat = b.raw_material(m);
    const std::vector<glm::vec3> p = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
    Json attrs;
    attrs["TEXCOORD_0"] = b.float_accessor({0, 1, 1, 1, 1, 0, 0, 0}, 2);
    // COLOR_0 as normalised bytes, the same at every vertex: (0.8, 0.6, 1.0).
    attrs["COLOR_0"] = b.unorm8_accessor({204, 153, 255, 204, 153, 255, 204, 153, 255, 204, 153, 255}, 3);
    b.mesh_with(p, {0, 1, 2, 0, 2, 3}, mat, attrs);
    head_on(b);
    const pm::Frame f = render(*b.load());
    const glm::vec3 factor = glm::vec3(0.5f, 1.0f, 0.25f) * glm::vec3(204, 153, 255) / 255.0f;
    for (int y = 0; y < kBlocks; ++y)
        for (int x = 0; x < kBlocks; ++x)
            expect_near_rel(block(f.layer(pm::Layer::combined), x, y), block_linear(x, y) * factor, 0.02f, at(x, y));
}

TEST(Textures, TextureTransformOffsetScaleRotation) {
    struct Case {
        Json transform;
        // Which texel block a frame block (x, y) shows.
        std::function<std::pair<int, int>(int, int)> source;
    };
    auto wrap = [](int i) { return ((i % kBlocks) + kBlocks) % kBlocks; };
    const std::vector<Case> cases = {
        // uv' = uv + (0.5, 0.25): two blocks right, one down.
        {{{"offset", {0.5, 0.25}}}, [&](int x, int y) { return std::pair{wrap(x + 2), wrap(y + 1)}; }},
        // uv' = 2 uv: a block's centre shows texel 2x + 1 (repeat).
        {{{"scale", {2.0, 2.0}}}, [&](int x, int y) { return std::pair{wrap(2 * x + 1), wrap(2 * y + 1)}; }},
        // By pi/2: uv' = (v, -u) (u' = c u + s v, v' = -s u + c v; the direction
        // the Khronos TextureTransformTest model marks green).
        {{{"rotation", kPi / 2}}, [&](int x, int y) { return std::pair{wrap(y), wrap(-x - 1)}; }},
    };
    for (std::size_t k = 0; k < cases.size(); ++k) {
        GltfBuilder b;
        const int tex = b.png_texture(kBlocks, kBlocks, block_texels(), 8, kNearest);
        textured_quad(b, b.raw_material(lambert_with({{"index", tex}, {"extensions", {{"KHR_texture_transform", cases[k].transform}}}})));
        head_on(b);
        const pm::Frame f = render(*b.load());
        for (int y = 0; y < kBlocks; ++y)
            for (int x = 0; x < kBlocks; ++x) {
                const auto [sx, sy] = cases[k].source(x, y);
                expect_near_rel(block(f.layer(pm::Layer::combined), x, y), block_linear(sx, sy), 0.02f,
                                "case " + std::to_string(k) + " " + at(x, y));
            }
    }
}

TEST(Textures, TexCoordOneIsUsedWhenNamed) {
    GltfBuilder b;
    const int tex = b.png_texture(kBlocks, kBlocks, block_texels(), 8, kNearest);
    textured_quad(b, b.raw_material(lambert_with({{"index", tex}, {"texCoord", 1}})), 1.0f, true);
    head_on(b);
    const pm::Frame f = render(*b.load());
    for (int y = 0; y < kBlocks; ++y)
        for (int x = 0; x < kBlocks; ++x)
            expect_near_rel(block(f.layer(pm::Layer::combined), x, y), block_linear(x, y), 0.02f, at(x, y));
}

TEST(Textures, WrapModesRepeatMirrorClamp) {
    // uv runs 0..2 over the quad: 8 frame blocks show the texture's 4 twice.
    const std::vector<std::pair<int, std::function<int(int)>>> modes = {
        {10497, [](int i) { return i % kBlocks; }},                                  // REPEAT
        {33648, [](int i) { return i < kBlocks ? i : 2 * kBlocks - 1 - i; }},        // MIRRORED_REPEAT
        {33071, [](int i) { return std::min(i, kBlocks - 1); }},                     // CLAMP_TO_EDGE
    };
    for (const auto& [mode, source] : modes) {
        GltfBuilder b;
        Json sampler = kNearest;
        sampler["wrapS"] = mode;
        sampler["wrapT"] = mode;
        const int tex = b.png_texture(kBlocks, kBlocks, block_texels(), 8, sampler);
        textured_quad(b, b.raw_material(lambert_with({{"index", tex}})), 2.0f);
        head_on(b);
        const pm::Frame f = render(*b.load());
        for (int y = 0; y < 2 * kBlocks; ++y)
            for (int x = 0; x < 2 * kBlocks; ++x)
                expect_near_rel(block(f.layer(pm::Layer::combined), x, y, 2 * kBlocks), block_linear(source(x), source(y)),
                                0.02f, "wrap " + std::to_string(mode) + " " + at(x, y));
    }
}

TEST(Textures, EmissiveTextureWithoutLightIsTheEmittedRadiance) {
    GltfBuilder b;
    const int tex = b.png_texture(kBlocks, kBlocks, block_texels(), 8, kNearest);
    const int mat = b.raw_material({{"pbrMetallicRoughness", {{"baseColorFactor", {0, 0, 0, 1}}, {"metallicFactor", 0.0}}},
                                    {"emissiveFactor", {1, 1, 1}},
                                    {"emissiveTexture", {{"index", tex}}},
                                    {"extensions", {{"KHR_materials_specular", {{"specularFactor", 0.0}}}}}});
    textured_quad(b, mat);
    head_on(b, 0.0f);
    const pm::Frame f = render(*b.load());
    for (int y = 0; y < kBlocks; ++y)
        for (int x = 0; x < kBlocks; ++x)
            expect_near_rel(block(f.layer(pm::Layer::emitted), x, y), block_linear(x, y), 0.02f, at(x, y));
}

TEST(Textures, MetallicRoughnessSwitchesMetalAndRoughPerBlock) {
    // Left half: B = 0 (dielectric), G = 1 (rough): Lambert, radiance = base
    // colour. Right half: B = 1, G = 0: a smooth metal mirror, and a delta
    // light seen through a delta lobe contributes nothing.
    GltfBuilder b;
    std::vector<std::uint16_t> mr;
    for (int y = 0; y < 2; ++y)
        for (int x = 0; x < 2; ++x) mr.insert(mr.end(), {0, std::uint16_t(x == 0 ? 255 : 0), std::uint16_t(x == 0 ? 0 : 255), 255});
    const int tex = b.png_texture(2, 2, mr, 8, kNearest);
    const int mat = b.raw_material({{"pbrMetallicRoughness",
                                     {{"baseColorFactor", {0.6, 0.5, 0.4, 1}}, {"metallicFactor", 1.0}, {"roughnessFactor", 1.0},
                                      {"metallicRoughnessTexture", {{"index", tex}}}}},
                                    {"doubleSided", true},
                                    {"extensions", {{"KHR_materials_specular", {{"specularFactor", 0.0}}}}}});
    textured_quad(b, mat);
    head_on(b);
    const pm::Frame f = render(*b.load());
    const pm::Image& img = f.layer(pm::Layer::combined);
    for (int y = 0; y < 2; ++y) {
        expect_near_rel(block(img, 0, y, 2), {0.6f, 0.5f, 0.4f}, 0.02f, "dielectric rough " + at(0, y));
        const glm::vec3 metal = block(img, 1, y, 2);
        EXPECT_LT(metal.x + metal.y + metal.z, 0.01f) << "smooth metal " << at(1, y);
    }
}

TEST(Textures, NormalMapWithAKnownSlopeGivesAKnownCosine) {
    // The map tilts the normal by 30 degrees towards the image's "up" (+Y in
    // tangent space = +y in the world here, glTF's convention); the light
    // comes from 30 degrees above: n.l = 1 (radiance = albedo). Tilted down
    // it would be cos 60 = 0.5. Tangents are generated (no TANGENT).
    const float tilt = kPi / 6;
    for (const float sign : {1.0f, -1.0f}) {
        GltfBuilder b;
        const std::uint16_t g = std::uint16_t(std::lround((0.5f + 0.5f * sign * std::sin(tilt)) * 65535.0f));
        const std::uint16_t z = std::uint16_t(std::lround((0.5f + 0.5f * std::cos(tilt)) * 65535.0f));
        const int tex = b.png_texture(1, 1, {32768, g, z, 65535}, 16, kNearest);
        const int mat = b.raw_material({{"pbrMetallicRoughness",
                                         {{"baseColorFactor", {0.5, 0.5, 0.5, 1}}, {"metallicFactor", 0.0}, {"roughnessFactor", 1.0}}},
                                        {"normalTexture", {{"index", tex}}},
                                        {"doubleSided", true},
                                        {"extensions", {{"KHR_materials_specular", {{"specularFactor", 0.0}}}}}});
        textured_quad(b, mat, 1.0f, false, true);
        b.ortho_camera({0, 0, 2}, {0, 0, 0, 1}, 1.0f);
        // Shines along (0, -sin 30, -cos 30): from above. Quaternion about +x by -30 degrees turns -Z there.
        b.directional_light({std::sin(-tilt / 2), 0, 0, std::cos(-tilt / 2)}, kPi);
        const pm::Frame f = render(*b.load());
        const float want = 0.5f * (sign > 0 ? 1.0f : std::cos(2 * tilt));
        const glm::vec3 got = block(f.layer(pm::Layer::combined), 1, 1, 2);
        EXPECT_NEAR(got.x, want, 0.02f * want) << (sign > 0 ? "tilted towards the light" : "tilted away");
    }
}

TEST(Textures, AlphaMaskCheckerCastsACheckerShadow) {
    // Floor z = 0 seen from below an occluder at z = 0.5 (the camera at z = 0.25
    // looks down, so only the floor is in view); the occluder's alpha is a
    // checker with 3 of 8 columns open per row, cut at 0.5.
    GltfBuilder b;
    std::vector<std::uint16_t> alpha;
    int open = 0;
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 8; ++x) {
            const bool hole = ((x + y) % 8) < 3;
            open += hole;
            alpha.insert(alpha.end(), {255, 255, 255, std::uint16_t(hole ? 20 : 235)});
        }
    const int tex = b.png_texture(8, 8, alpha, 8, kNearest);
    Json m = lambert_with({{"index", tex}}, {{"alphaMode", "MASK"}, {"alphaCutoff", 0.5}});
    const std::vector<glm::vec3> p = {{-1, -1, 0.5f}, {1, -1, 0.5f}, {1, 1, 0.5f}, {-1, 1, 0.5f}};
    b.mesh_with(p, {0, 1, 2, 0, 2, 3}, b.raw_material(m), {{"TEXCOORD_0", b.float_accessor({0, 1, 1, 1, 1, 0, 0, 0}, 2)}});
    b.quad({-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}, b.diffuse(glm::vec3(0.5f)));
    b.ortho_camera({0, 0, 0.25f}, {0, 0, 0, 1}, 1.0f);
    b.directional_light({0, 0, 0, 1}, kPi);
    const pm::Frame f = render(*b.load());
    const pm::Image& img = f.layer(pm::Layer::combined);
    double sum = 0.0;
    for (int y = 0; y < kRes; ++y)
        for (int x = 0; x < kRes; ++x) sum += pixel(img, x, y).x;
    const double lit = sum / (kRes * kRes) / 0.5;
    const double want = open / 64.0;
    EXPECT_NEAR(lit, want, 0.02 * want) << "lit fraction of the floor";
}

TEST(Textures, TexturedEmitterLightsAsItsTextureAndSamplesTheBrightTexel) {
    // A 2 x 2 quad at z = 1 facing down, its emissive texture black except one
    // texel (x, y in [-0.5, 0]: 1/16 of the area) of radiance S; a floor of
    // albedo a at z = 0 seen from below the emitter. Floor radiance =
    // a / pi x E, E = S h^2 / r^4 integrated over the bright texel.
    constexpr float kS = 10.0f, kAlbedo = 0.5f;
    GltfBuilder b;
    std::vector<std::uint16_t> texels(4 * 4 * 4, 0);
    for (int i = 0; i < 16; ++i) texels[std::size_t(4 * i + 3)] = 255;
    for (int c = 0; c < 3; ++c) texels[std::size_t(4 * (2 * 4 + 1) + c)] = 255; // texel (1, 2)
    const int tex = b.png_texture(4, 4, texels, 8, kNearest);
    const int emitter = b.raw_material({{"pbrMetallicRoughness", {{"baseColorFactor", {0, 0, 0, 1}}, {"metallicFactor", 0.0}}},
                                        {"emissiveFactor", {1, 1, 1}},
                                        {"emissiveTexture", {{"index", tex}}},
                                        {"extensions", {{"KHR_materials_emissive_strength", {{"emissiveStrength", kS}}},
                                                        {"KHR_materials_specular", {{"specularFactor", 0.0}}}}}});
    // A 4 x 4 grid of quads (one per texel: the power table is per triangle),
    // facing -z; uv = ((x + 1) / 2, (1 - y) / 2).
    std::vector<glm::vec3> p;
    std::vector<float> uv;
    std::vector<std::uint32_t> idx;
    for (int j = 0; j <= 4; ++j)
        for (int i = 0; i <= 4; ++i) {
            const float x = -1.0f + 0.5f * i, y = -1.0f + 0.5f * j;
            p.push_back({x, y, 1.0f});
            uv.insert(uv.end(), {(x + 1.0f) / 2.0f, (1.0f - y) / 2.0f});
        }
    for (int j = 0; j < 4; ++j)
        for (int i = 0; i < 4; ++i) {
            const auto a = std::uint32_t(j * 5 + i), bb = a + 1, c = a + 5, d = a + 6;
            idx.insert(idx.end(), {a, c, d, a, d, bb}); // CCW seen from below
        }
    b.mesh_with(p, idx, emitter, {{"TEXCOORD_0", b.float_accessor(uv, 2)}});
    b.quad({-2, -2, 0}, {2, -2, 0}, {2, 2, 0}, {-2, 2, 0}, b.diffuse(glm::vec3(kAlbedo)));
    b.ortho_camera({0, 0, 0.5f}, {0, 0, 0, 1}, 1.0f);
    const auto scene = b.load();
    auto analytic = [&](float x, float y) {
        double e = 0.0;
        const int n = 200;
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j) {
                const double sx = -0.5 + 0.5 * (i + 0.5) / n, sy = -0.5 + 0.5 * (j + 0.5) / n;
                const double r2 = (sx - x) * (sx - x) + (sy - y) * (sy - y) + 1.0;
                e += 1.0 / (r2 * r2) * (0.25 / (n * n));
            }
        return float(kAlbedo / kPi * kS * e);
    };
    const pm::Frame f = render(*scene, 16);
    const pm::Image& img = f.layer(pm::Layer::direct);
    // Means over 8 x 8 pixel windows (x, y = world position of the window's centre).
    for (const auto& [x, y] : std::vector<std::pair<float, float>>{{-0.25f, -0.25f}, {0.5f, 0.5f}, {-0.75f, 0.5f}}) {
        const int px = int((x + 1.0f) / 2.0f * kRes), py = int((1.0f - y) / 2.0f * kRes);
        glm::vec3 sum(0.0f);
        float sum2 = 0.0f;
        for (int dy = -4; dy < 4; ++dy)
            for (int dx = -4; dx < 4; ++dx) {
                const glm::vec3 v = pixel(img, px + dx, py + dy);
                sum += v;
                sum2 += v.x * v.x;
            }
        const float mean = sum.x / 64.0f, want = analytic(x, y);
        EXPECT_NEAR(mean, want, 0.05f * want) << "floor under (" << x << ", " << y << ")";
        // Sampled by power: nearly every shadow ray goes to the bright texel, so
        // pixels agree (by area, 15 of 16 would miss it: relative spread ~1).
        const float spread = std::sqrt(std::max(0.0f, sum2 / 64.0f - mean * mean)) / mean;
        EXPECT_LT(spread, 0.35f) << "pixel-to-pixel spread under (" << x << ", " << y << ")";
    }
}

TEST(Textures, MipMapsByRayConesReduceAliasingOfADistantChecker) {
    // A 64 x 64 black/white checker (texel = one square) repeated 16 times on
    // a ground plane running to the horizon, 1 sample per pixel, against the
    // same plane supersampled (256 spp, no mip-maps: the box-filtered truth).
    auto scene_with = [](int min_filter) {
        GltfBuilder b;
        std::vector<std::uint16_t> t;
        for (int y = 0; y < 64; ++y)
            for (int x = 0; x < 64; ++x) {
                const std::uint16_t v = (x + y) % 2 ? 255 : 0;
                t.insert(t.end(), {v, v, v, 255});
            }
        const int tex = b.png_texture(64, 64, t, 8, {{"magFilter", 9729}, {"minFilter", min_filter}});
        const float s = 40.0f;
        const std::vector<glm::vec3> p = {{-s, 0, s}, {s, 0, s}, {s, 0, -s}, {-s, 0, -s}};
        Json m = lambert_with({{"index", tex}});
        b.mesh_with(p, {0, 1, 2, 0, 2, 3}, b.raw_material(m),
                    {{"TEXCOORD_0", b.float_accessor({0, 16, 16, 16, 16, 0, 0, 0}, 2)}});
        b.camera({0, 1, 4}, pm::test::look_rotation(glm::normalize(glm::vec3(0, -0.35f, -1))), 0.8f);
        b.directional_light(pm::test::look_rotation({0, -1, 0}), kPi);
        return b.load();
    };
    const auto mip = scene_with(9987), plain = scene_with(9729); // LINEAR_MIPMAP_LINEAR, LINEAR
    auto combined = [](const pm::Scene& s, int spp) {
        pm::Frame f = render(s, spp);
        return f.layer(pm::Layer::combined);
    };
    const pm::Image truth = combined(*plain, 256);
    auto rmse = [&](const pm::Image& img) {
        double e = 0.0;
        for (std::size_t i = 0; i < img.rgb.size(); ++i) e += double(img.rgb[i] - truth.rgb[i]) * (img.rgb[i] - truth.rgb[i]);
        return std::sqrt(e / double(img.rgb.size()));
    };
    const double e_mip = rmse(combined(*mip, 1)), e_plain = rmse(combined(*plain, 1));
    std::cout << "[          ] 1 spp RMSE against 256 spp: mip-mapped " << e_mip << ", no mip-maps " << e_plain << "\n";
    EXPECT_LT(e_mip, 0.6 * e_plain);
}
