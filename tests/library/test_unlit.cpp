// KHR_materials_unlit: a surface seen in its base colour (factor x vertex
// colour x texture) whatever light falls on it, that scatters nothing (it
// shadows what is behind it and lights nothing) and is no light source.
#include "../support/direct_light_render.hpp"
#include "../support/gltf_builder.hpp"

#include <photonmap/photonmap.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace {

using pm::test::GltfBuilder;
using pm::test::pixel;

constexpr int kRes = 16;
const glm::vec3 kBase(0.2f, 0.5f, 0.8f);

int unlit(GltfBuilder& b, glm::vec3 base) {
    return b.raw_material({{"pbrMetallicRoughness",
                            {{"baseColorFactor", {base.x, base.y, base.z, 1.0}}, {"metallicFactor", 1.0}}},
                           {"extensions", {{"KHR_materials_unlit", nlohmann::json::object()}}}});
}

// Seen head-on from +Z by an orthographic camera over [-1, 1]^2: an unlit
// quad on the left half (vertex colours halve its red), a white diffuse one
// on the right; a directional light along -Z of irradiance `irradiance`.
std::shared_ptr<const pm::Scene> side_by_side(float irradiance) {
    GltfBuilder b;
    b.ortho_camera({0, 0, 2}, {0, 0, 0, 1}, 1.0f);
    b.directional_light({0, 0, 0, 1}, irradiance);
    const int u = unlit(b, kBase);
    b.mesh_with({{-1, -1, 0}, {0, -1, 0}, {0, 1, 0}, {-1, 1, 0}}, {0, 1, 2, 0, 2, 3}, u,
                {{"COLOR_0", b.float_accessor({0.5f, 1, 1, 0.5f, 1, 1, 0.5f, 1, 1, 0.5f, 1, 1}, 3)}});
    b.quad({0, -1, 0}, {1, -1, 0}, {1, 1, 0}, {0, 1, 0}, b.diffuse(glm::vec3(1.0f)));
    return b.load();
}

} // namespace

TEST(Unlit, ShowsItsBaseColourWhateverTheLight) {
    const glm::vec3 shown = kBase * glm::vec3(0.5f, 1.0f, 1.0f);
    for (const float irradiance : {1.0f, 1000.0f}) {
        const auto scene = side_by_side(irradiance);
        const pm::Frame f = pm::test::render_without_maps(*scene, kRes, 4);
        const glm::vec3 left = pixel(f.layer(pm::Layer::combined), kRes / 4, kRes / 2);
        const glm::vec3 right = pixel(f.layer(pm::Layer::combined), 3 * kRes / 4, kRes / 2);
        for (int c = 0; c < 3; ++c) {
            EXPECT_NEAR(left[c], shown[c], 1e-5f) << "irradiance " << irradiance << " channel " << c;
            // The lit diffuse half beside it: irradiance / pi, so the light is on.
            EXPECT_NEAR(right[c], irradiance / 3.14159265f, 1e-3f * irradiance) << "channel " << c;
        }
        EXPECT_EQ(pixel(f.layer(pm::Layer::direct), kRes / 4, kRes / 2), glm::vec3(0.0f));
        EXPECT_EQ(pixel(f.layer(pm::Layer::emitted), kRes / 4, kRes / 2), left);
    }
}

TEST(Unlit, ScattersNothingAndIsNoLight) {
    GltfBuilder b;
    b.ortho_camera({0, 0, 2}, {0, 0, 0, 1}, 1.0f);
    b.directional_light({0, 0, 0, 1}, 3.14159265f);
    // A white floor at z = 0 with a small unlit blocker above its middle.
    b.quad({-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}, b.diffuse(glm::vec3(1.0f)));
    b.quad({-0.25f, -0.25f, 0.5f}, {0.25f, -0.25f, 0.5f}, {0.25f, 0.25f, 0.5f}, {-0.25f, 0.25f, 0.5f},
           unlit(b, kBase));
    const auto scene = b.load();
    ASSERT_EQ(scene->lights().size(), 1u) << "the directional light only";
    const pm::Material& m = scene->materials()[1];
    EXPECT_TRUE(m.unlit);
    EXPECT_FALSE(m.is_diffuse() || m.is_specular() || m.is_emissive());
    EXPECT_TRUE(scene->effects().emission.enabled) << scene->effects().emission.reason;

    // Photon maps too: the unlit quad absorbs what reaches it.
    pm::PhotonSettings ps;
    ps.global_photons = 20'000;
    const auto maps = pm::PhotonMaps::build(*scene, ps);
    pm::RenderSettings rs;
    rs.width = rs.height = kRes;
    rs.spp = rs.max_spp = 4;
    const pm::Frame f = pm::render(*scene, *maps, scene->camera(0), rs);
    // Its own pixels show the base colour; the floor is lit around it and
    // gets nothing from it: the floor beside it reads 1 (direct), and no
    // pixel reads more than the lit floor or the base colour.
    EXPECT_NEAR(pixel(f.layer(pm::Layer::combined), kRes / 2, kRes / 2).z, kBase.z, 1e-5f);
    EXPECT_NEAR(pixel(f.layer(pm::Layer::direct), 1, 1).x, 1.0f, 1e-3f);
    const pm::Image& ind = f.layer(pm::Layer::indirect);
    for (float v : ind.rgb) EXPECT_LT(std::abs(v), 1e-6f) << "nothing scatters light back onto the floor";
}
