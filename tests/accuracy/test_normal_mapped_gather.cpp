// Final-gather records on a normal-mapped surface. A Lambert floor (y = 0)
// whose normal map tilts the shading normal by 1.5, 3 or 25 degrees towards
// +x or -x in alternating 0.25 m stripes, lit only indirectly: a sun
// travelling along +x (parallel to the floor, which it never reaches) lights
// a diffuse wall at x = 4 (6 m high), 3 to 5 m from the floor the camera
// sees. Stripes tilted towards the wall gather more of its light than those
// tilted away. The indirect layer with the records (the default) must match
// the per-sample gather, which uses the shading normal, on each set of
// stripes within 1 %. Before, the records gathered about the photon's
// geometric normal, and both sets of stripes read the same, between the two.
// Records are now turned to the shading normal by their vector irradiance
// (1.5 degrees), and a normal tilted more than 2 degrees gathers for itself.
#include "../support/gltf_builder.hpp"

#include <photonmap/photonmap.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace {

constexpr int kStripes = 32; // across the floor's 8 m: 0.25 m each

std::shared_ptr<const pm::Scene> striped_floor_scene(float tilt) {
    pm::test::GltfBuilder b;
    // Tangent-space normals tilted about the v axis, towards +u and -u in turn.
    std::vector<std::uint16_t> texels;
    for (int i = 0; i < kStripes; ++i) {
        const float sx = (i % 2 ? -1.0f : 1.0f) * std::sin(tilt);
        texels.insert(texels.end(), {std::uint16_t(std::lround((0.5f + 0.5f * sx) * 65535.0f)), 32768,
                                     std::uint16_t(std::lround((0.5f + 0.5f * std::cos(tilt)) * 65535.0f)), 65535});
    }
    const int tex = b.png_texture(kStripes, 1, texels, 16, {{"magFilter", 9728}, {"minFilter", 9728}});
    const int floor = b.raw_material(
        {{"pbrMetallicRoughness", {{"baseColorFactor", {0.5, 0.5, 0.5, 1}}, {"metallicFactor", 0.0}, {"roughnessFactor", 1.0}}},
         {"normalTexture", {{"index", tex}}},
         {"doubleSided", true},
         {"extensions", {{"KHR_materials_specular", {{"specularFactor", 0.0}}}}}});
    // u runs along +x (the tangent), v along +z; CCW seen from above.
    const float s = 4.0f;
    b.mesh_with({{-s, 0, -s}, {-s, 0, s}, {s, 0, s}, {s, 0, -s}}, {0, 1, 2, 0, 2, 3}, floor,
                {{"TEXCOORD_0", b.float_accessor({0, 0, 0, 1, 1, 1, 1, 0}, 2)},
                 {"NORMAL", b.float_accessor({0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0}, 3)}});
    // The wall x = 4, y in [0, 6], facing -x.
    b.quad({s, 0, -s}, {s, 0, s}, {s, 6, s}, {s, 6, -s}, b.diffuse(glm::vec3(0.8f)));
    b.directional_light(pm::test::look_rotation({1, 0, 0}), 4.0f);
    // Straight down at x, z in [-1, 1]: 3 to 5 m from the wall.
    b.ortho_camera({0, 3, 0}, pm::test::look_rotation({0, -1, 0}), 1.0f);
    return b.load();
}

void expect_records_match_the_gather(float degrees, double min_contrast) {
    const float tilt = degrees * 3.14159265f / 180.0f;
    const auto scene = striped_floor_scene(tilt);
    pm::PhotonSettings ps;
    ps.global_photons = 1'600'000;
    ps.caustics = pm::Toggle::off;
    const auto maps = pm::PhotonMaps::build(*scene, ps);
    pm::RenderSettings rs;
    rs.width = rs.height = 64;
    rs.spp = rs.max_spp = 16;
    rs.gather_rays = 16;
    double sum[2][2] = {}; // [caches][towards the wall]
    int count[2] = {};
    for (const bool caches : {true, false}) {
        pm::RenderOptions ro;
        ro.record_caches = caches;
        ro.photons_view = false;
        ro.aux_layers = true;
        const pm::Frame f = pm::render(*scene, *maps, scene->camera(0), rs, ro);
        ASSERT_TRUE(f.has(pm::Layer::indirect));
        ASSERT_TRUE(f.aux.has_value());
        const pm::Image& ind = f.layer(pm::Layer::indirect);
        for (std::size_t i = 0; i < ind.rgb.size(); i += 3) {
            const float nx = f.aux->normal.rgb[i]; // the shading normal's x: + towards the wall
            if (std::abs(nx) < 0.5f * std::sin(tilt)) continue; // a pixel across a stripe edge
            const int towards = nx > 0.0f ? 1 : 0;
            sum[caches ? 1 : 0][towards] += ind.rgb[i + 1];
            if (caches) ++count[towards];
        }
    }
    ASSERT_GT(count[0], 500);
    ASSERT_GT(count[1], 500);
    const double off_away = sum[0][0] / count[0], off_towards = sum[0][1] / count[1];
    const double on_away = sum[1][0] / count[0], on_towards = sum[1][1] / count[1];
    std::printf("tilt %4.1f deg: indirect, stripes tilted away / towards the wall: per-sample gather %.5f / %.5f (contrast %.3f), "
                "records %.5f / %.5f (%.4f / %.4f of the gather)\n",
                degrees, off_away, off_towards, off_towards / off_away, on_away, on_towards, on_away / off_away,
                on_towards / off_towards);
    EXPECT_GT(off_towards / off_away, min_contrast) << "the stripes must differ for the test to mean anything";
    EXPECT_NEAR(on_away / off_away, 1.0, 0.01) << "stripes tilted away from the wall";
    EXPECT_NEAR(on_towards / off_towards, 1.0, 0.01) << "stripes tilted towards the wall";
}

} // namespace

TEST(NormalMappedGather, RecordsFollowTheShadingNormal) {
    expect_records_match_the_gather(1.5f, 1.02);
    expect_records_match_the_gather(3.0f, 1.1);
    expect_records_match_the_gather(25.0f, 3.0);
}
