// A mesh wound against its own NORMALs (an inside-out sphere, as the sphere
// generator of scripts/make_spot_glossy.py wrote it) renders as the same mesh
// wound the normals' way: the loader turns such triangles round. Before, every
// shading normal lay on the far side of its triangle, so make_surface shaded
// the sphere flat (a rough copper highlight in facets, 0.87 RMSE in the
// cornell-plastic highlight region) and took its outside for the back.
#include "../support/gltf_builder.hpp"

#include <photonmap/photonmap.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

namespace {

std::shared_ptr<const pm::Scene> glossy_sphere(bool wound_against_normals) {
    pm::test::GltfBuilder b;
    const int floor = b.diffuse({0.5f, 0.5f, 0.5f});
    b.quad({-2, -1, -2}, {-2, -1, 2}, {2, -1, 2}, {2, -1, -2}, floor);
    // Coarse (16 segments) so that flat facets would be many pixels wide.
    b.sphere({0, 0, 0}, 0.8f, b.mirror({0.95f, 0.64f, 0.54f}, 0.25f), 16, false, wound_against_normals);
    b.point_light({1.5f, 2.0f, 3.0f}, {1, 1, 1}, 20.0f);
    b.camera({0, 0, 3}, {0, 0, 0, 1}, 0.8f);
    return b.load();
}

pm::Frame render(const pm::Scene& scene) {
    pm::PhotonSettings ps;
    ps.global_photons = 20'000;
    ps.caustic_photons = 20'000;
    const auto maps = pm::PhotonMaps::build(scene, ps);
    pm::RenderSettings rs;
    rs.width = rs.height = 48;
    rs.spp = rs.max_spp = 4;
    rs.gather_rays = 2;
    return pm::render(scene, *maps, scene.camera(0), rs);
}

bool warns_of_turned_triangles(const pm::Scene& scene) {
    return std::any_of(scene.warnings().begin(), scene.warnings().end(),
                       [](const std::string& w) { return w.find("wound against their NORMALs") != std::string::npos; });
}

} // namespace

TEST(Winding, TrianglesWoundAgainstTheirNormalsRenderAsTheNormalsSay) {
    const auto good = glossy_sphere(false), inside_out = glossy_sphere(true);
    EXPECT_FALSE(warns_of_turned_triangles(*good)) << (good->warnings().empty() ? "" : good->warnings()[0]);
    EXPECT_TRUE(warns_of_turned_triangles(*inside_out));
    const pm::Frame a = render(*good), b = render(*inside_out);
    const pm::Image& sa = a.layer(pm::Layer::specular);
    const pm::Image& sb = b.layer(pm::Layer::specular);
    const double mean = pm::mean_rgb(sa).x;
    ASSERT_GT(mean, 0.01) << "the sphere has a highlight";
    // Same triangles, same normals, same front: equal up to the intersection's rounding.
    EXPECT_LT(pm::rmse(sb, sa), 0.01 * mean + 1e-4) << "mean " << mean;
    EXPECT_LT(pm::rmse(b.layer(pm::Layer::combined), a.layer(pm::Layer::combined)),
              0.01 * pm::mean_rgb(a.layer(pm::Layer::combined)).x);
}

// The shipped scenes are the benchmark and reference scenes: each must say
// with its winding what its NORMALs say, so that another renderer (one that
// orients by the winding) sees the same scene, and the loader has nothing to
// correct. The generators' spheres were wound inside out until they were fixed.
TEST(Winding, EveryShippedSceneIsWoundTheWayItsNormalsPoint) {
    std::vector<std::filesystem::path> scenes;
    for (const auto& e : std::filesystem::recursive_directory_iterator(PHOTONMAP_SCENES_DIR)) {
        const std::string ext = e.path().extension().string();
        if (e.is_regular_file() && (ext == ".gltf" || ext == ".glb")) scenes.push_back(e.path());
    }
    ASSERT_FALSE(scenes.empty()) << "no scene under " << PHOTONMAP_SCENES_DIR;
    for (const auto& path : scenes) {
        SCOPED_TRACE(path.string());
        const auto scene = pm::Scene::load(path);
        std::string warnings;
        for (const std::string& w : scene->warnings()) warnings += "\n  " + w;
        EXPECT_FALSE(warns_of_turned_triangles(*scene)) << warnings;
    }
}
