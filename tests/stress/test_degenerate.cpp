// Case 7, degenerate geometry: zero-area and needle triangles, duplicate
// vertices, coincident (z-fighting) faces, a camera inside a mesh, a light
// inside a closed mesh, a scene with no geometry and one with no lights.
#include "stress_support.hpp"

#include "geometry/embree_scene.hpp"
#include "scene/make_surface.hpp"

#include <gtest/gtest.h>

#include <pmmintrin.h>
#include <thread>
#include <xmmintrin.h>

namespace {

// Loads on a fresh thread: its floating-point state has flush-to-zero off,
// as on a service's request thread (the render workers turn it on).
std::shared_ptr<const pm::Scene> load_on_fresh_thread(const pm::test::GltfBuilder& b) {
    std::shared_ptr<const pm::Scene> scene;
    std::exception_ptr error;
    std::thread([&] {
        // A new thread inherits its creator's floating-point state: clear it.
        _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_OFF);
        _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_OFF);
        try {
            scene = b.load();
        } catch (...) {
            error = std::current_exception();
        }
    }).join();
    if (error) std::rethrow_exception(error);
    return scene;
}

void lit_room(pm::test::GltfBuilder& b) {
    b.box({-1, -1, -1}, {1, 1, 1}, b.diffuse(glm::vec3(0.6f)), true);
    b.quad({-0.3f, 0.99f, -0.3f}, {0.3f, 0.99f, -0.3f}, {0.3f, 0.99f, 0.3f}, {-0.3f, 0.99f, 0.3f},
           b.emissive(glm::vec3(8.0f)));
    b.camera({0.0f, 0.0f, 0.95f}, {0, 0, 0, 1}, 1.2f);
}

pm::Frame build_and_render(const pm::Scene& scene, std::uint64_t photons = 20'000, int size = 16) {
    pm::PhotonSettings ps;
    ps.global_photons = photons;
    ps.caustic_photons = photons;
    const auto maps = pm::PhotonMaps::build(scene, ps);
    EXPECT_TRUE(pm::stress::photons_ok(*maps));
    return pm::render(scene, *maps, scene.camera(0), pm::stress::small_render(size, 4, 4));
}

} // namespace

TEST(Degenerate, ZeroAreaNeedleAndDuplicateVertexTrianglesAreHarmless) {
    pm::test::GltfBuilder plain;
    lit_room(plain);
    pm::test::GltfBuilder b;
    lit_room(b);
    // One mesh of trouble across the middle of the room: duplicate vertices,
    // collinear points, exact zero area, and needles 1 m long whose widths
    // (1e-3 .. 1e-30 m) put their normals' squared length into and below
    // the float denormal range; the same vertex repeated under several indices.
    std::vector<glm::vec3> pos = {{-0.5f, 0.0f, 0.0f}, {0.5f, 0.0f, 0.0f}, {0.0f, 0.0f, 0.0f},  // collinear
                                  {0.1f, 0.1f, 0.1f},  {0.1f, 0.1f, 0.1f}, {0.1f, 0.1f, 0.1f},  // one point
                                  {-0.5f, 0.2f, 0.0f}, {-0.5f, 0.2f, 0.0f}, {0.5f, 0.2f, 0.0f}}; // duplicate
    std::vector<std::uint32_t> idx = {0, 1, 2, 3, 4, 5, 6, 7, 8};
    for (float w : {1e-3f, 1e-7f, 1e-12f, 1e-19f, 1e-20f, 1e-25f, 1e-30f}) {
        // At y = 0 so that the width is representable (next to -0.3 it would round away).
        const auto base = std::uint32_t(pos.size());
        pos.insert(pos.end(), {{-0.5f, 0.0f, 0.2f}, {0.5f, 0.0f, 0.2f}, {0.0f, w, 0.2f}});
        idx.insert(idx.end(), {base, base + 1, base + 2});
    }
    const int diffuse = b.diffuse(glm::vec3(0.5f));
    b.mesh(pos, idx, diffuse);
    // The same needles as an emitter: its area is ~1e-3 m^2 at most.
    b.mesh(pos, idx, b.emissive(glm::vec3(1.0f)));
    const auto scene = load_on_fresh_thread(b);
    bool warned = false;
    for (const auto& w : scene->warnings()) warned |= w.find("degenerate") != std::string::npos;
    EXPECT_TRUE(warned) << "degenerate triangles are dropped with a warning";

    const pm::Frame f = build_and_render(*scene);
    ASSERT_TRUE(pm::stress::frame_ok(f));
    const pm::Frame ref = build_and_render(*plain.load());
    // The needles are all but invisible: the image is the room's.
    EXPECT_NEAR(pm::stress::mean(f.layer(pm::Layer::combined)) / pm::stress::mean(ref.layer(pm::Layer::combined)),
                1.0, 0.05);
}

TEST(Degenerate, EveryKeptTriangleHasANormalWithDenormalsFlushed) {
    // Regression: the loader kept a needle whose normal's squared length is
    // denormal (a 1e-19 m wide sliver); the passes run with denormals flushed
    // to zero, where normalising it gave NaN, and rays along its edge hit it.
    pm::test::GltfBuilder b;
    std::vector<glm::vec3> pos;
    std::vector<std::uint32_t> idx;
    for (float w : {1e-17f, 1e-18f, 5e-19f, 2e-19f, 1e-19f, 5e-20f}) {
        const auto base = std::uint32_t(pos.size());
        pos.insert(pos.end(), {{-0.5f, 0.0f, 0.0f}, {0.5f, 0.0f, 0.0f}, {0.0f, w, 0.0f}});
        idx.insert(idx.end(), {base, base + 1, base + 2});
    }
    pos.insert(pos.end(), {{-1, -1, -1}, {1, -1, -1}, {0, 1, -1}});
    idx.insert(idx.end(), {18, 19, 20});
    b.mesh(pos, idx, b.diffuse(glm::vec3(0.5f)));
    b.point_light({0, 0, 1}, glm::vec3(1.0f), 1.0f);
    const auto scene = load_on_fresh_thread(b);
    // As the render and photon workers do.
    std::thread([&] {
        pm::detail::enable_flush_to_zero();
        for (const auto& mesh : scene->data().meshes)
            for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
                const glm::vec3& a = mesh.positions[mesh.indices[3 * t]];
                const glm::vec3 n = glm::normalize(glm::cross(mesh.positions[mesh.indices[3 * t + 1]] - a,
                                                              mesh.positions[mesh.indices[3 * t + 2]] - a));
                EXPECT_TRUE(std::isfinite(n.x) && std::isfinite(n.y) && std::isfinite(n.z)) << "triangle " << t;
            }
        // A ray along the needles' common edge hits one of them, or nothing: never a NaN normal.
        for (int i = 0; i < 100; ++i) {
            const pm::detail::Ray r{{-0.4f + 0.008f * float(i), 0.0f, 1.0f}, {0, 0, -1}};
            const pm::detail::Hit h = scene->data().bvh->intersect(r);
            if (!h.valid()) continue;
            const pm::detail::Surface s = pm::detail::make_surface(scene->data(), r, h);
            ASSERT_TRUE(std::isfinite(s.ng.x + s.ng.y + s.ng.z)) << "ray " << i;
        }
    }).join();
}

TEST(Degenerate, MeshOfOnlyDegenerateTrianglesIsASceneError) {
    pm::test::GltfBuilder b;
    lit_room(b);
    b.mesh({{0, 0, 0}, {1, 1, 1}, {2, 2, 2}, {0, 0, 0}}, {0, 1, 2, 0, 3, 1}, b.diffuse(glm::vec3(0.5f)));
    EXPECT_THROW(load_on_fresh_thread(b), pm::SceneError);
}

TEST(Degenerate, CoincidentFacesStayBetweenTheirMaterials) {
    // A red and a green floor in the same plane, and an emitter coincident
    // with the ceiling: whichever face wins, the floor is red, green or a mix,
    // never brighter than the brighter of the two alone.
    auto scene_with = [](int which) {
        pm::test::GltfBuilder b;
        lit_room(b);
        const int red = b.diffuse({0.8f, 0.1f, 0.1f}), green = b.diffuse({0.1f, 0.8f, 0.1f});
        const glm::vec3 a{-0.8f, -0.99f, -0.8f}, c{0.8f, -0.99f, 0.8f};
        if (which != 1) b.quad(a, {a.x, a.y, c.z}, c, {c.x, a.y, a.z}, red);
        if (which != 0) b.quad(a, {a.x, a.y, c.z}, c, {c.x, a.y, a.z}, green);
        if (which == 2) b.quad({-0.3f, 0.99f, -0.3f}, {0.3f, 0.99f, -0.3f}, {0.3f, 0.99f, 0.3f}, {-0.3f, 0.99f, 0.3f},
                               b.diffuse(glm::vec3(0.9f)));
        return b.load();
    };
    const pm::Frame red = build_and_render(*scene_with(0)), green = build_and_render(*scene_with(1)),
                    both = build_and_render(*scene_with(2));
    ASSERT_TRUE(pm::stress::frame_ok(both));
    const pm::PixelRect floor{0, 12, 16, 16};
    const glm::dvec3 r = pm::mean_rgb(red.layer(pm::Layer::combined), floor),
                     g = pm::mean_rgb(green.layer(pm::Layer::combined), floor),
                     m = pm::mean_rgb(both.layer(pm::Layer::combined), floor);
    for (int c = 0; c < 3; ++c) {
        EXPECT_LE(m[c], std::max(r[c], g[c]) * 1.1) << "channel " << c;
        EXPECT_GE(m[c], std::min(r[c], g[c]) * 0.5) << "channel " << c;
    }
}

TEST(Degenerate, CameraInsideAClosedMeshSeesBlack) {
    // An opaque closed box floating in a lit room, the camera inside it: no
    // light gets in, and the box is far enough from every other surface that
    // no density estimate reaches across its walls either.
    pm::test::GltfBuilder b;
    b.box({-2, -2, -2}, {2, 2, 2}, b.diffuse(glm::vec3(0.6f)), true);
    b.point_light({0.0f, 1.5f, 0.0f}, glm::vec3(1.0f), 20.0f);
    b.box({-0.5f, -0.5f, -0.5f}, {0.5f, 0.5f, 0.5f}, b.diffuse(glm::vec3(0.7f)), false);
    b.camera({0.1f, 0.0f, 0.2f}, pm::test::look_rotation(glm::normalize(glm::vec3(0.3f, -0.2f, -1.0f))), 1.5f);
    const auto scene = b.load();
    const pm::Frame f = build_and_render(*scene, 40'000);
    ASSERT_TRUE(pm::stress::frame_ok(f));
    for (pm::Layer l : pm::kAllLayers)
        if (f.has(l)) EXPECT_EQ(pm::stress::max_value(f.layer(l)), 0.0) << pm::to_string(l);
}

TEST(Degenerate, LightInsideAClosedMeshLeavesTheRoomBlack) {
    // A point light and an emissive ball inside an opaque closed box: the
    // room around it, seen from outside, stays exactly black.
    pm::test::GltfBuilder b;
    b.box({-2, -2, -2}, {2, 2, 2}, b.diffuse(glm::vec3(0.6f)), true);
    b.box({-0.5f, -0.5f, -0.5f}, {0.5f, 0.5f, 0.5f}, b.diffuse(glm::vec3(0.7f)), false);
    b.point_light({0.1f, 0.2f, 0.0f}, glm::vec3(1.0f), 20.0f);
    b.sphere({-0.2f, -0.2f, 0.1f}, 0.1f, b.emissive(glm::vec3(5.0f)), 12);
    b.camera({1.5f, 1.0f, 1.8f}, pm::stress::toward({1.5f, 1.0f, 1.8f}, {0, 0, 0}), 1.2f);
    const auto scene = b.load();
    pm::PhotonSettings ps;
    ps.global_photons = 40'000;
    const auto maps = pm::PhotonMaps::build(*scene, ps);
    ASSERT_GT(maps->stats().global_stored, 0u);
    for (const auto& p : maps->data().global)
        ASSERT_LE(std::max({std::abs(p.position.x), std::abs(p.position.y), std::abs(p.position.z)}), 0.5001f);
    const pm::Frame f = pm::render(*scene, *maps, scene->camera(0), pm::stress::small_render(16, 4, 4));
    ASSERT_TRUE(pm::stress::frame_ok(f));
    for (pm::Layer l : pm::kAllLayers)
        if (f.has(l)) EXPECT_EQ(pm::stress::max_value(f.layer(l)), 0.0) << pm::to_string(l);
}

// glTF JSON of a builder, without the buffer when it would be empty
// (no geometry): glTF requires byteLength >= 1.
std::shared_ptr<const pm::Scene> load_without_empty_buffer(const pm::test::GltfBuilder& b) {
    nlohmann::json doc = nlohmann::json::parse(b.json());
    if (doc["buffers"][0]["byteLength"] == 0) doc.erase("buffers");
    const std::string text = doc.dump();
    // The default light off: a scene with no light is to stay black here.
    pm::LoadOptions o{.allow_external_files = false, .source_name = "test scene"};
    o.default_light = false;
    return pm::Scene::load_from_memory({reinterpret_cast<const unsigned char*>(text.data()), text.size()}, o);
}

TEST(Degenerate, SceneWithNoGeometryOrNoLightsRendersBlack) {
    for (int variant : {0, 1, 2}) {
        SCOPED_TRACE(variant == 0 ? "no geometry" : variant == 1 ? "no lights" : "nothing at all");
        pm::test::GltfBuilder b;
        if (variant == 1) b.box({-1, -1, -1}, {1, 1, 1}, b.diffuse(glm::vec3(0.6f)), true);
        if (variant == 0) b.point_light({0, 0, 0}, glm::vec3(1.0f), 10.0f);
        b.camera({0, 0, 0.5f}, {0, 0, 0, 1}, 1.0f); // glTF needs one node at least
        const auto scene = load_without_empty_buffer(b);
        EXPECT_FALSE(scene->warnings().empty());
        for (pm::Toggle t : {pm::Toggle::automatic, pm::Toggle::on}) {
            pm::PhotonSettings ps;
            ps.global_photons = 1000;
            ps.caustic_photons = 1000;
            ps.global_map = ps.caustics = t;
            const auto maps = pm::PhotonMaps::build(*scene, ps);
            EXPECT_EQ(maps->stats().global_stored, 0u);
            const pm::Frame f = pm::render(*scene, *maps, scene->camera(0), pm::stress::small_render(8, 1, 1));
            ASSERT_TRUE(pm::stress::frame_ok(f));
            EXPECT_EQ(pm::stress::max_value(f.layer(pm::Layer::combined)), 0.0);
        }
    }
}
