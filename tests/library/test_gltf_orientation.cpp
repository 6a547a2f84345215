// Which way surfaces face, against analytic answers: back-face culling of
// single-sided materials (mirrored nodes included: glTF's front is the
// clockwise side when det(M) < 0), normal maps on mirrored nodes, tangents
// split where mirrored uv layouts share vertices, and the default camera of
// a flat scene. The cases are those of the Khronos NegativeScaleTest,
// TwoSidedPlane and mirrored-uv assets, reduced to one quad or two.
#include "../support/direct_light_render.hpp"
#include "../support/gltf_builder.hpp"
#include "gltf/gltf_tangents.hpp"

#include <photonmap/photonmap.hpp>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace {

using pm::test::GltfBuilder;
using Json = nlohmann::json;

constexpr float kPi = 3.14159265358979f;
constexpr int kRes = 32;

const Json kNearest = {{"magFilter", 9728}, {"minFilter", 9728}};

pm::Frame render(const pm::Scene& scene) { return pm::test::render_without_maps(scene, kRes, 4); }
using pm::test::pixel;
glm::vec3 centre(const pm::Image& img) { return pixel(img, img.width / 2, img.height / 2); }

// The square [-1, 1]^2 at height z, front towards +z (CCW seen from +z) or -z.
void square(GltfBuilder& b, float z, bool front_to_plus_z, int material) {
    if (front_to_plus_z) b.quad({-1, -1, z}, {1, -1, z}, {1, 1, z}, {-1, 1, z}, material);
    else b.quad({-1, -1, z}, {-1, 1, z}, {1, 1, z}, {1, -1, z}, material);
}

// Orthographic camera at +Z looking down -Z; the frame is [-1, 1]^2.
void camera_at_plus_z(GltfBuilder& b) { b.ortho_camera({0, 0, 2}, {0, 0, 0, 1}, 1.0f); }

// An emitter of radiance `l` that reflects nothing, so a pixel reads l exactly.
// A grey Lambertian (albedo 0.5, no specular layer), double-sided, whose
// 16-bit normal map tilts every normal by kTilt towards +v in tangent space.
constexpr float kTilt = kPi / 6;
int tilted_normal_map_material(GltfBuilder& b) {
    const std::uint16_t g = std::uint16_t(std::lround((0.5f + 0.5f * std::sin(kTilt)) * 65535.0f));
    const std::uint16_t z = std::uint16_t(std::lround((0.5f + 0.5f * std::cos(kTilt)) * 65535.0f));
    const int tex = b.png_texture(1, 1, {32768, g, z, 65535}, 16, kNearest);
    return b.raw_material({{"pbrMetallicRoughness",
                            {{"baseColorFactor", {0.5, 0.5, 0.5, 1}}, {"metallicFactor", 0.0}, {"roughnessFactor", 1.0}}},
                           {"normalTexture", {{"index", tex}}},
                           {"doubleSided", true},
                           {"extensions", {{"KHR_materials_specular", {{"specularFactor", 0.0}}}}}});
}

int black_emitter(GltfBuilder& b, float l, bool double_sided) {
    return b.emissive(glm::vec3(l), glm::vec3(0.0f), double_sided);
}

} // namespace

TEST(GltfOrientation, CameraSeesThroughTheBackOfASingleSidedSurface) {
    // B (radiance 0.25) faces the camera at z = 0; A (radiance 1) at z = 0.5
    // shows the camera its back. Single-sided, A is culled and the camera sees
    // B; double-sided, it sees A's back emit.
    struct Case {
        const char* what;
        bool mirrored_node; // A authored facing +z under scale (1, 1, -1): det < 0 turns its front to -z
        bool double_sided;
        float want;
    };
    for (const Case& c : {Case{"single-sided", false, false, 0.25f}, Case{"single-sided, mirrored node", true, false, 0.25f},
                          Case{"double-sided", false, true, 1.0f}, Case{"double-sided, mirrored node", true, true, 1.0f}}) {
        SCOPED_TRACE(c.what);
        GltfBuilder b;
        square(b, 0.0f, true, black_emitter(b, 0.25f, false));
        const int a = black_emitter(b, 1.0f, c.double_sided);
        if (c.mirrored_node) {
            square(b, 0.0f, true, a);
            b.set_last_node({{"translation", {0, 0, 0.5}}, {"scale", {1, 1, -1}}});
        } else {
            square(b, 0.5f, false, a);
        }
        camera_at_plus_z(b);
        const pm::Frame f = render(*b.load());
        EXPECT_NEAR(centre(f.layer(pm::Layer::combined)).x, c.want, 1e-4f);
    }
}

TEST(GltfOrientation, MirroredNodeFacesItsAuthoredFrontTowardsTheCamera) {
    // A authored facing -z under scale (1, 1, -1) faces +z in the world: the
    // camera sees its front (radiance 1), not B behind it.
    GltfBuilder b;
    square(b, -0.5f, true, black_emitter(b, 0.25f, false));
    square(b, 0.0f, false, black_emitter(b, 1.0f, false));
    b.set_last_node({{"translation", {0, 0, 0.5}}, {"scale", {1, 1, -1}}});
    camera_at_plus_z(b);
    const pm::Frame f = render(*b.load());
    EXPECT_NEAR(centre(f.layer(pm::Layer::combined)).x, 1.0f, 1e-4f);
}

TEST(GltfOrientation, ACulledBackFaceStillCastsItsShadow) {
    // Culling is for camera rays only: A (single-sided, back to the camera and
    // to the light) hides nothing from the camera but still shadows B. Were A
    // seen, its lit back would read 0.8; were it culled for light too, B would
    // read its albedo 0.5.
    GltfBuilder b;
    square(b, 0.0f, true, b.diffuse(glm::vec3(0.5f)));
    square(b, 0.5f, false, b.diffuse(glm::vec3(0.8f), false));
    camera_at_plus_z(b);
    b.directional_light({0, 0, 0, 1}, kPi); // shines along -z
    const pm::Frame f = render(*b.load());
    EXPECT_EQ(centre(f.layer(pm::Layer::direct)).x, 0.0f);
    EXPECT_LT(centre(f.layer(pm::Layer::combined)).x, 0.05f);

    GltfBuilder open; // the control: B alone reads its albedo
    square(open, 0.0f, true, open.diffuse(glm::vec3(0.5f)));
    camera_at_plus_z(open);
    open.directional_light({0, 0, 0, 1}, kPi);
    EXPECT_NEAR(centre(render(*open.load()).layer(pm::Layer::combined)).x, 0.5f, 0.01f);
}

namespace {

// A normal map tilting the normal by 30 degrees towards the image's "up"
// (glTF: +Y in tangent space), on the quad [-1, 1]^2 whose uv (0, 0) is at
// the top-left corner (-1, 1), under a directional light from 30 degrees above
// (+y). Unmirrored the tilt meets the light: n.l = 1, radiance = albedo 0.5.
struct NormalMapped {
    bool with_tangents = false;      // TANGENT given, else generated
    Json node = Json::object();      // the quad's node transform
};

pm::Frame render_normal_mapped(const NormalMapped& q) {
    const float tilt = kTilt;
    GltfBuilder b;
    const int mat = tilted_normal_map_material(b);
    Json attrs = {{"TEXCOORD_0", b.float_accessor({0, 1, 1, 1, 1, 0, 0, 0}, 2)},
                  {"NORMAL", b.float_accessor({0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1}, 3)}};
    if (q.with_tangents) attrs["TANGENT"] = b.float_accessor({1, 0, 0, 1, 1, 0, 0, 1, 1, 0, 0, 1, 1, 0, 0, 1}, 4);
    b.mesh_with({{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}}, {0, 1, 2, 0, 2, 3}, mat, attrs);
    b.set_last_node(q.node);
    camera_at_plus_z(b);
    // Shines along (0, -sin 30, -cos 30): from above.
    b.directional_light({std::sin(-tilt / 2), 0, 0, std::cos(-tilt / 2)}, kPi);
    return render(*b.load());
}

} // namespace

TEST(GltfOrientation, NormalMapOnAMirroredNodeMirrorsItsSlope) {
    // Mirrored in y (det < 0) the image is upside down on the quad, its "up"
    // is -y and the tilt turns away from the light: n.l = cos 60. Mirrored in
    // x the image's up stays +y: n.l = 1. Both with TANGENT given (its w flips
    // with det) and generated (from the mirrored geometry).
    for (const bool with_tangents : {false, true}) {
        SCOPED_TRACE(with_tangents ? "TANGENT given" : "tangents generated");
        const float plain = 0.5f, turned_away = 0.5f * std::cos(kPi / 3);
        const struct {
            const char* what;
            Json node;
            float want;
        } cases[] = {{"no mirror", Json::object(), plain},
                     {"mirrored in y", {{"scale", {1, -1, 1}}}, turned_away},
                     {"mirrored in x", {{"scale", {-1, 1, 1}}}, plain},
                     {"rotated 180 degrees about z", {{"rotation", {0, 0, 1, 0}}}, turned_away}};
        for (const auto& c : cases) {
            const pm::Frame f = render_normal_mapped({with_tangents, c.node});
            EXPECT_NEAR(centre(f.layer(pm::Layer::combined)).x, c.want, 0.02f * c.want) << c.what;
        }
    }
}

namespace {

// Two quads side by side sharing the edge x = 0, front +z. The left one's u
// runs along +x, the right one's along -x (its uv layout mirrored onto the
// left one's, as modellers do for symmetric objects); v runs down the image
// (-y) on both, so u = 1 on the shared vertices of both.
struct MirroredPair {
    std::vector<glm::vec3> positions{{-1, -1, 0}, {0, -1, 0}, {0, 1, 0}, {-1, 1, 0}, {1, -1, 0}, {1, 1, 0}};
    std::vector<glm::vec3> normals = std::vector<glm::vec3>(6, glm::vec3(0, 0, 1));
    std::vector<glm::vec2> uv{{0, 1}, {1, 1}, {1, 0}, {0, 0}, {0, 1}, {0, 0}};
    std::vector<std::uint32_t> indices{0, 1, 2, 0, 2, 3, /* right: */ 1, 4, 5, 1, 5, 2};
};

} // namespace

TEST(GltfOrientation, TangentsAreSplitWhereMirroredUvLayoutsShareVertices) {
    MirroredPair m;
    const pm::detail::GeneratedTangents g = pm::detail::generate_tangents(m.positions, m.normals, m.uv, m.indices);
    // The two shared vertices (1 and 2) get one copy each, for the right quad.
    ASSERT_EQ(g.copies.size(), 2u);
    ASSERT_EQ(g.tangents.size(), 8u);
    for (std::size_t corner = 0; corner < m.indices.size(); ++corner) {
        const bool right = corner >= 6;
        const std::uint32_t v = m.indices[corner];
        SCOPED_TRACE("corner " + std::to_string(corner) + " vertex " + std::to_string(v));
        const std::uint32_t original = v < 6 ? v : g.copies[v - 6];
        EXPECT_EQ(m.positions[original], (MirroredPair{}.positions[MirroredPair{}.indices[corner]]));
        const glm::vec4 t = g.tangents[v];
        // Tangent along dP/du: +x on the left, -x on the right.
        EXPECT_NEAR(t.x, right ? -1.0f : 1.0f, 1e-5f);
        EXPECT_NEAR(t.y, 0.0f, 1e-5f);
        EXPECT_NEAR(t.z, 0.0f, 1e-5f);
        // Bitangent cross(n, t) * w is the image's up, +y, on both.
        const glm::vec3 bitangent = glm::cross(glm::vec3(0, 0, 1), glm::vec3(t)) * t.w;
        EXPECT_NEAR(bitangent.y, 1.0f, 1e-5f);
    }
}

TEST(GltfOrientation, NormalMapAcrossAMirroredUvSeamShadesBothHalvesAlike) {
    // The pair above, normal-mapped (30 degrees towards the image's up) and lit
    // from 30 degrees above: every pixel reads the albedo 0.5, next to the seam
    // too, where unsplit shared vertices would average +x and -x into nothing.
    const float tilt = kTilt;
    MirroredPair m;
    GltfBuilder b;
    const int mat = tilted_normal_map_material(b);
    std::vector<float> uv, n;
    for (const glm::vec2& t : m.uv) uv.insert(uv.end(), {t.x, t.y});
    for (const glm::vec3& v : m.normals) n.insert(n.end(), {v.x, v.y, v.z});
    b.mesh_with(m.positions, m.indices, mat, {{"TEXCOORD_0", b.float_accessor(uv, 2)}, {"NORMAL", b.float_accessor(n, 3)}});
    camera_at_plus_z(b);
    b.directional_light({std::sin(-tilt / 2), 0, 0, std::cos(-tilt / 2)}, kPi);
    const pm::Frame f = render(*b.load());
    const pm::Image& img = f.layer(pm::Layer::combined);
    int off = 0;
    for (int y = 1; y < kRes - 1; ++y)
        for (int x = 1; x < kRes - 1; ++x) {
            const float got = pixel(img, x, y).x;
            if (std::abs(got - 0.5f) > 0.01f && off++ < 5) ADD_FAILURE() << "pixel " << x << ", " << y << ": " << got;
        }
    EXPECT_EQ(off, 0) << "pixels off the albedo";
}

TEST(GltfOrientation, DefaultCameraSeesAFlatHorizontalSceneFromAbove) {
    // TwoSidedPlane: a plane y = 0 and no camera. From +Z it would be edge-on;
    // the default camera looks at it from 45 degrees above, so it fills the
    // middle of the frame (a double-sided emitter reads its radiance there).
    GltfBuilder b;
    b.quad({-1, 0, 1}, {1, 0, 1}, {1, 0, -1}, {-1, 0, -1}, black_emitter(b, 1.0f, true));
    const auto scene = b.load();
    const pm::Camera cam = scene->camera(0);
    EXPECT_LT(cam.forward.y, -0.5f) << "looks down on the plane";
    const pm::Frame frame = render(*scene);
    const pm::Image& img = frame.layer(pm::Layer::combined);
    int lit = 0;
    for (int y = 0; y < kRes; ++y)
        for (int x = 0; x < kRes; ++x) lit += pixel(img, x, y).x > 0.5f;
    EXPECT_NEAR(centre(img).x, 1.0f, 1e-4f);
    EXPECT_GT(lit, kRes * kRes / 5) << "pixels that see the plane";
}
