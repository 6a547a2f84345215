// EXT_mesh_gpu_instancing: a node's mesh is copied once per instance, at
// node world x T x R x S, mirrored instances keep their triangles facing
// the way their normals say, and malformed attributes are a SceneError that
// names the attribute and its accessor.
#include "scene/scene_data.hpp"
#include "../support/gltf_builder.hpp"

#include <photonmap/error.hpp>
#include <photonmap/gltf_input.hpp>
#include <photonmap/scene.hpp>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <string>

namespace {

using pm::test::GltfBuilder;

// A unit right triangle in z = 0 facing +z (NORMAL +z), on a node at z = -5
// with `instancing` as its EXT_mesh_gpu_instancing object.
GltfBuilder instanced_triangle(const std::function<nlohmann::json(GltfBuilder&)>& instancing) {
    GltfBuilder b;
    const int mat = b.diffuse(glm::vec3(0.5f), false);
    const glm::vec3 up(0.0f, 0.0f, 1.0f);
    b.mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {0, 1, 2}, mat, {up, up, up});
    const nlohmann::json ext = instancing(b);
    b.set_last_node({{"translation", {0, 0, -5}}, {"extensions", {{"EXT_mesh_gpu_instancing", ext}}}});
    return b;
}

// Three instances: as is; moved 10 in x and turned 90 degrees about z;
// moved 10 in y and mirrored in x (negative determinant).
nlohmann::json three_instances(GltfBuilder& b) {
    const float h = std::sqrt(0.5f);
    const int t = b.float_accessor({0, 0, 0, 10, 0, 0, 0, 10, 0}, 3);
    const int r = b.float_accessor({0, 0, 0, 1, 0, 0, h, h, 0, 0, 0, 1}, 4); // x, y, z, w
    const int s = b.float_accessor({1, 1, 1, 1, 1, 1, -1, 1, 1}, 3);
    return {{"attributes", {{"TRANSLATION", t}, {"ROTATION", r}, {"SCALE", s}}}};
}

} // namespace

TEST(GltfInstancing, EachInstanceIsACopyAtNodeTimesItsTransform) {
    const GltfBuilder b = instanced_triangle(three_instances);
    const auto scene = b.load();
    ASSERT_EQ(scene->triangle_count(), 3u);
    // Instance 1 spans x 9..10, instance 2 x -1..0 and y 10..11; all at z = -5.
    const pm::Bounds& box = scene->bounds();
    EXPECT_NEAR(box.lo.x, -1.0f, 1e-5f);
    EXPECT_NEAR(box.hi.x, 10.0f, 1e-5f);
    EXPECT_NEAR(box.lo.y, 0.0f, 1e-5f);
    EXPECT_NEAR(box.hi.y, 11.0f, 1e-5f);
    EXPECT_NEAR(box.lo.z, -5.0f, 1e-5f);
    EXPECT_NEAR(box.hi.z, -5.0f, 1e-5f);

    // Every copy, the mirrored one too, faces +z by its winding and its normals.
    const auto& meshes = scene->data().meshes;
    ASSERT_EQ(meshes.size(), 3u);
    for (const auto& m : meshes) {
        ASSERT_EQ(m.indices.size(), 3u);
        const glm::vec3 a = m.positions[m.indices[0]], b1 = m.positions[m.indices[1]], c = m.positions[m.indices[2]];
        EXPECT_GT(glm::cross(b1 - a, c - a).z, 0.0f) << m.name;
        for (const glm::vec3& n : m.normals) EXPECT_NEAR(n.z, 1.0f, 1e-5f) << m.name;
    }
    EXPECT_NE(meshes[2].name.find("instance 2"), std::string::npos) << meshes[2].name;

    // What the service's pre-check counts before any buffer is decoded.
    const std::string text = b.json();
    const pm::GltfInput input =
        pm::GltfInput::read({reinterpret_cast<const unsigned char*>(text.data()), text.size()}, {});
    EXPECT_EQ(input.instanced_triangles(), 3u);
}

TEST(GltfInstancing, MalformedAttributesNameTheAttributeAndAccessor) {
    struct Case {
        const char* what;
        std::function<nlohmann::json(GltfBuilder&)> ext;
        std::string expected;
    };
    const std::string at = "nodes[0].extensions.EXT_mesh_gpu_instancing.attributes";
    const Case cases[] = {
        {"counts differ",
         [](GltfBuilder& b) {
             const int t = b.float_accessor({0, 0, 0, 1, 0, 0}, 3);
             const int s = b.float_accessor({1, 1, 1}, 3);
             return nlohmann::json{{"attributes", {{"TRANSLATION", t}, {"SCALE", s}}}};
         },
         at + ".SCALE → accessors[4]"},
        {"rotation not VEC4",
         [](GltfBuilder& b) {
             const int r = b.float_accessor({0, 0, 0}, 3);
             return nlohmann::json{{"attributes", {{"ROTATION", r}}}};
         },
         at + ".ROTATION → accessors[3]"},
        {"zero rotation",
         [](GltfBuilder& b) {
             const int r = b.float_accessor({0, 0, 0, 1, 0, 0, 0, 0}, 4);
             return nlohmann::json{{"attributes", {{"ROTATION", r}}}};
         },
         at + ".ROTATION → accessors[3]"},
        {"no attribute", [](GltfBuilder&) { return nlohmann::json{{"attributes", nlohmann::json::object()}}; }, at},
    };
    for (const Case& c : cases) {
        const GltfBuilder b = instanced_triangle(c.ext);
        try {
            (void)b.load();
            ADD_FAILURE() << c.what << ": loaded";
        } catch (const pm::SceneError& e) {
            EXPECT_EQ(e.where().element, c.expected) << c.what << ": " << e.what();
        }
    }
}

TEST(GltfInstancing, KhronosSimpleInstancingHas125Cubes) {
    const auto model = std::filesystem::path(PHOTONMAP_SHARED_DIR) /
                       "external/gltf-sample-assets/Models/SimpleInstancing/glTF-Binary/SimpleInstancing.glb";
    if (!std::filesystem::exists(model)) GTEST_SKIP() << model << " not present";
    const auto scene = pm::Scene::load(model.string());
    EXPECT_EQ(scene->triangle_count(), 125u * 12u);
    // The last instance: at (10, 10, 10), scale 2, so the grid reaches past 10.
    EXPECT_GT(scene->bounds().hi.x, 10.5f);
}
