// The environment light through the public API: a lone Lambert sphere under
// a constant environment (radiance a L everywhere), a diffuse plane under an
// image with one bright patch (analytic irradiance, direct and photon map),
// a mirror showing the environment, and the default light of light-less scenes.
#include "../support/gltf_builder.hpp"
#include "../support/hdr_images.hpp"

#include "photons/photon_maps_data.hpp"
#include "photons/radiance_estimate.hpp"
#include <photonmap/photonmap.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

namespace {

constexpr float kAlbedo = 0.6f;
const glm::vec3 kSky(0.8f, 1.0f, 1.25f);

pm::LoadOptions options_with(std::optional<pm::Environment> env, bool default_light = true) {
    pm::LoadOptions o{.allow_external_files = false, .source_name = "test scene"};
    o.environment = std::move(env);
    o.default_light = default_light;
    return o;
}

std::shared_ptr<const pm::Scene> sphere_scene(const pm::LoadOptions& o) {
    pm::test::GltfBuilder b;
    // Finely tessellated: a shading normal tilted from its facet loses the sliver
    // of its hemisphere below the facet (blocked by the sphere itself), which at
    // 64 segments cost one sample of 17 at a silhouette pixel.
    b.sphere({0, 0, 0}, 1.0f, b.diffuse(glm::vec3(kAlbedo)), 256);
    b.camera({0, 0, 3.5f}, pm::test::look_rotation({0, 0, -1}), 0.75f);
    return b.load(o);
}

glm::vec3 px(const pm::Image& img, int x, int y) {
    const float* p = &img.rgb[(std::size_t(y) * img.width + x) * 3];
    return {p[0], p[1], p[2]};
}

pm::Frame render(const pm::Scene& scene, int size, int spp, int area_samples, std::uint64_t global = 20000) {
    pm::PhotonSettings ps;
    ps.global_photons = global;
    ps.caustic_photons = 10000;
    const auto maps = pm::PhotonMaps::build(scene, ps);
    pm::RenderSettings rs;
    rs.width = rs.height = size;
    rs.spp = spp;
    rs.area_samples = area_samples;
    return pm::render(scene, *maps, scene.camera(0), rs);
}

// The patch map of the plane test: rows 6..8 of 32 (theta 33.75..50.6 deg),
// columns 20..23 of 64, radiance 64.
pm::Image patch() { return pm::test::patch_image(64, 32, 20, 24, 6, 9, 64.0f); }
double patch_irradiance_up() {
    const double t0 = M_PI * 6 / 32, t1 = M_PI * 9 / 32;
    return 64.0 * (4 * 2.0 * M_PI / 64) * 0.5 * (std::sin(t1) * std::sin(t1) - std::sin(t0) * std::sin(t0));
}

} // namespace

// The sphere sees only the environment (it is convex), so the full GI is
// direct light E = pi L and radiance a/pi E = a L at every pixel on it; the
// indirect component (final gather rays all escape) must stay zero.
TEST(EnvironmentLight, LoneLambertSphereUnderConstantEnvironment) {
    const auto scene = sphere_scene(options_with(pm::Environment::constant(kSky)));
    ASSERT_FALSE(scene->default_light());
    ASSERT_EQ(scene->lights().size(), 1u);
    EXPECT_EQ(scene->lights()[0].type, pm::LightType::environment);
    const float r = 0.5f * scene->bounds().diagonal() * 1.001f;
    EXPECT_NEAR(scene->lights()[0].power.y, M_PI * r * r * 4.0 * M_PI * kSky.y, 1e-3 * scene->lights()[0].power.y);

    const pm::Frame f = render(*scene, 48, 4, 1);
    const pm::Image& combined = f.layer(pm::Layer::combined);
    const pm::Image& emitted = f.layer(pm::Layer::emitted);
    int on_sphere = 0, background = 0;
    for (int y = 0; y < 48; ++y)
        for (int x = 0; x < 48; ++x) {
            const glm::vec3 e = px(emitted, x, y), c = px(combined, x, y);
            if (e == glm::vec3(0.0f)) { // every sample hit the sphere
                ++on_sphere;
                for (int k = 0; k < 3; ++k)
                    ASSERT_NEAR(c[k], kAlbedo * kSky[k], 0.01f * kAlbedo * kSky[k]) << x << "," << y << " channel " << k;
            } else if (glm::length(e - kSky) < 1e-6f) {
                ++background; // the camera sees the environment itself
                ASSERT_LT(glm::length(c - kSky), 1e-5f);
            }
        }
    EXPECT_GT(on_sphere, 400);
    EXPECT_GT(background, 400);
    if (f.has(pm::Layer::indirect)) {
        double indirect = 0.0;
        for (float v : f.layer(pm::Layer::indirect).rgb) indirect += v;
        EXPECT_EQ(indirect, 0.0);
    }
}

// The same through the image path (a uniform image: importance sampling and
// MIS instead of the constant's cosine sampling), within 1 % on average over
// each quarter of the sphere and 5 % per pixel.
TEST(EnvironmentLight, LoneLambertSphereUnderUniformImage) {
    pm::Image img(16, 8);
    for (std::size_t i = 0; i < img.rgb.size(); ++i) img.rgb[i] = 1.0f;
    pm::Environment env{kSky, {}, pm::test::encode_exr_image(img)};
    const auto scene = sphere_scene(options_with(env));
    const pm::Frame f = render(*scene, 32, 16, 16);
    const pm::Image& combined = f.layer(pm::Layer::combined);
    const pm::Image& emitted = f.layer(pm::Layer::emitted);
    glm::dvec3 quarter[4]{};
    int count[4]{};
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 32; ++x) {
            if (px(emitted, x, y) != glm::vec3(0.0f)) continue;
            const glm::vec3 c = px(combined, x, y);
            for (int k = 0; k < 3; ++k) EXPECT_NEAR(c[k], kAlbedo * kSky[k], 0.05f * kAlbedo * kSky[k]) << x << "," << y;
            const int q = (x >= 16) + 2 * (y >= 16);
            quarter[q] += glm::dvec3(c);
            ++count[q];
        }
    for (int q = 0; q < 4; ++q) {
        ASSERT_GT(count[q], 50);
        for (int k = 0; k < 3; ++k)
            EXPECT_NEAR(quarter[q][k] / count[q], kAlbedo * kSky[k], 0.01 * kAlbedo * kSky[k]) << "quarter " << q;
    }
}

// A diffuse plane (normal +Y) under a black map with one bright patch in the
// upper hemisphere, sent as a Radiance .hdr: the plane's centre gets
// E = L dphi (sin^2 theta1 - sin^2 theta0) / 2, from shadow rays (direct) and
// from the photons that left the environment (global map).
TEST(EnvironmentLight, PlaneUnderOneBrightPatch) {
    pm::test::GltfBuilder b;
    const float s = 5.0f;
    b.quad({-s, 0, -s}, {-s, 0, s}, {s, 0, s}, {s, 0, -s}, b.diffuse(glm::vec3(0.5f)));
    b.camera({0, 3, 0}, pm::test::look_rotation({0, -1, 0}), 0.2f);
    const auto scene = b.load(options_with(pm::Environment{glm::vec3(1.0f), {}, pm::test::encode_rgbe(patch())}));
    const double e = patch_irradiance_up();

    pm::PhotonSettings ps;
    ps.global_photons = 200'000;
    ps.caustics = pm::Toggle::off;
    const auto maps = pm::PhotonMaps::build(*scene, ps);
    const auto& d = maps->data();
    // Nine disjoint discs (k = 800 photons reach ~0.5 m here): the mean's noise is ~1.2 %.
    double photon_e = 0.0;
    for (float x : {-1.5f, 0.0f, 1.5f})
        for (float z : {-1.5f, 0.0f, 1.5f}) {
            const pm::detail::EstimateQuery q{{x, 0, z}, {0, 1, 0}, 800, 2.0f};
            photon_e += pm::detail::estimate_irradiance(d.global, q).x / 9.0;
        }
    EXPECT_NEAR(photon_e, e, 0.04 * e) << "global-map irradiance";

    pm::RenderSettings rs;
    rs.width = rs.height = 9;
    rs.spp = 16;
    rs.area_samples = 4;
    const pm::Frame f = pm::render(*scene, *maps, scene->camera(0), rs);
    const pm::Image& direct = f.layer(pm::Layer::direct);
    const double expected = 0.5 / M_PI * e;
    double sum = 0.0;
    for (int y = 0; y < 9; ++y)
        for (int x = 0; x < 9; ++x) {
            EXPECT_NEAR(px(direct, x, y).x, expected, 0.02 * expected) << x << "," << y;
            sum += px(direct, x, y).x;
        }
    EXPECT_NEAR(sum / 81.0, expected, 0.01 * expected);
    // Looking straight down the camera sees the plane, not the patch.
    EXPECT_EQ(px(f.layer(pm::Layer::emitted), 4, 4).x, 0.0f);
}

// The same map as OpenEXR bytes gives the same light.
TEST(EnvironmentLight, ExrAndHdrAgree) {
    pm::test::GltfBuilder b;
    b.quad({-1, 0, -1}, {-1, 0, 1}, {1, 0, 1}, {1, 0, -1}, b.diffuse(glm::vec3(0.5f)));
    const auto hdr = b.load(options_with(pm::Environment{glm::vec3(1.0f), {}, pm::test::encode_rgbe(patch())}));
    const auto exr = b.load(options_with(pm::Environment{glm::vec3(1.0f), {}, pm::test::encode_exr_image(patch())}));
    EXPECT_NEAR(hdr->lights()[0].power.x, exr->lights()[0].power.x, 1e-4 * exr->lights()[0].power.x);
    EXPECT_THROW(b.load(options_with(pm::Environment{glm::vec3(1.0f), {}, {'n', 'o', 'p', 'e'}})), pm::SceneError);
    EXPECT_THROW(b.load(options_with(pm::Environment::from_file("/nonexistent/sky.hdr"))), pm::SceneError);
    EXPECT_THROW(b.load(options_with(pm::Environment::constant(glm::vec3(-1.0f)))), pm::SceneError);
}

// A perfect mirror facing the camera shows the environment behind the camera
// (specular path to an escaping ray).
TEST(EnvironmentLight, MirrorReflectsTheEnvironment) {
    pm::test::GltfBuilder b;
    const float s = 2.0f;
    b.quad({-s, -s, 0}, {s, -s, 0}, {s, s, 0}, {-s, s, 0}, b.mirror());
    b.camera({0, 0, 3}, pm::test::look_rotation({0, 0, -1}), 0.3f);
    const auto scene = b.load(options_with(pm::Environment::constant(kSky)));
    const pm::Frame f = render(*scene, 8, 4, 1, 1000);
    const glm::vec3 c = px(f.layer(pm::Layer::combined), 4, 4);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(c[k], kSky[k], 0.02f * kSky[k]);
}

TEST(DefaultLight, AddedOnlyWhenTheSceneHasNoLight) {
    const auto lightless = sphere_scene(options_with(std::nullopt));
    EXPECT_TRUE(lightless->default_light());
    ASSERT_EQ(lightless->lights().size(), 1u);
    EXPECT_EQ(lightless->lights()[0].type, pm::LightType::environment);
    EXPECT_TRUE(lightless->effects().environment.enabled);
    bool warned = false;
    for (const std::string& w : lightless->warnings()) warned |= w.find("default light") != std::string::npos;
    EXPECT_TRUE(warned);

    const auto off = sphere_scene(options_with(std::nullopt, false));
    EXPECT_FALSE(off->default_light());
    EXPECT_TRUE(off->lights().empty());

    pm::test::GltfBuilder b;
    b.sphere({0, 0, 0}, 1.0f, b.diffuse(glm::vec3(kAlbedo)));
    b.point_light({0, 3, 0}, glm::vec3(1.0f), 10.0f);
    const auto lit = b.load(options_with(std::nullopt));
    EXPECT_FALSE(lit->default_light());
    EXPECT_EQ(lit->lights().size(), 1u);
    EXPECT_FALSE(lit->effects().environment_light);
}

// The Khronos Duck has no light: with the default light it renders finite
// and not black, with the default light off it stays black.
TEST(DefaultLight, LightlessDuckIsVisible) {
    const std::filesystem::path duck =
        std::filesystem::path(PHOTONMAP_SHARED_DIR) / "external/gltf-sample-assets/Models/Duck/glTF-Binary/Duck.glb";
    if (!std::filesystem::exists(duck)) GTEST_SKIP() << duck << " not present";
    for (const bool on : {true, false}) {
        pm::LoadOptions o;
        o.default_light = on;
        const auto scene = pm::Scene::load(duck, o);
        EXPECT_EQ(scene->default_light(), on);
        const pm::Frame f = render(*scene, 32, 1, 1, 5000);
        const pm::Image& img = f.layer(pm::Layer::combined);
        double sum = 0.0;
        bool finite = true;
        for (float v : img.rgb) {
            finite &= std::isfinite(v);
            sum += v;
        }
        EXPECT_TRUE(finite);
        if (on) EXPECT_GT(sum / img.rgb.size(), 0.05) << "default light on";
        else EXPECT_EQ(sum, 0.0) << "default light off";
    }
}

// An image environment carried by the glTF itself: scenes[0].extras names a
// bufferView holding the .hdr bytes (docs/environment.md).
TEST(EnvironmentLight, ImageNamedByTheGltfSceneExtras) {
    pm::test::GltfBuilder b;
    b.quad({-1, 0, -1}, {-1, 0, 1}, {1, 0, 1}, {1, 0, -1}, b.diffuse(glm::vec3(0.5f)));
    nlohmann::json doc = nlohmann::json::parse(b.json());
    const std::vector<unsigned char> hdr = pm::test::encode_rgbe(patch());
    static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string b64;
    for (std::size_t i = 0; i < hdr.size(); i += 3) {
        const unsigned v = (hdr[i] << 16) | ((i + 1 < hdr.size() ? hdr[i + 1] : 0) << 8) |
                           (i + 2 < hdr.size() ? hdr[i + 2] : 0);
        b64 += {t[v >> 18], t[(v >> 12) & 63], i + 1 < hdr.size() ? t[(v >> 6) & 63] : '=',
                i + 2 < hdr.size() ? t[v & 63] : '='};
    }
    doc["buffers"].push_back({{"byteLength", hdr.size()}, {"uri", "data:application/octet-stream;base64," + b64}});
    doc["bufferViews"].push_back({{"buffer", 1}, {"byteLength", hdr.size()}});
    doc["scenes"][0]["extras"] = {{"photonmap_environment",
                                   {{"bufferView", doc["bufferViews"].size() - 1}, {"radiance", {2.0, 1.0, 0.5}}}}};
    const std::string text = doc.dump();
    auto load = [&](const pm::LoadOptions& o) {
        return pm::Scene::load_from_memory({reinterpret_cast<const unsigned char*>(text.data()), text.size()}, o);
    };
    const auto scene = load(options_with(std::nullopt));
    ASSERT_EQ(scene->lights().size(), 1u);
    EXPECT_FALSE(scene->default_light());
    const auto plain = b.load(options_with(pm::Environment{glm::vec3(1.0f), {}, hdr}));
    EXPECT_NEAR(scene->lights()[0].power.x, 2.0f * plain->lights()[0].power.x, 1e-3f * plain->lights()[0].power.x);
    EXPECT_NEAR(scene->lights()[0].power.z, 0.5f * plain->lights()[0].power.z, 1e-3f * plain->lights()[0].power.z);
    // The load options override the glTF's own environment.
    const auto over = load(options_with(pm::Environment::constant(glm::vec3(3.0f))));
    EXPECT_EQ(over->lights()[0].intensity, glm::vec3(3.0f));
}

// A bad environment named by the glTF is refused with the exact member in
// where().element, down to the array entry or the bufferView whose bytes are
// no image.
TEST(EnvironmentLight, BadGltfEnvironmentNamesTheMember) {
    pm::test::GltfBuilder b;
    b.quad({-1, 0, -1}, {-1, 0, 1}, {1, 0, 1}, {1, 0, -1}, b.diffuse(glm::vec3(0.5f)));
    auto element_of = [&](nlohmann::json environment, const nlohmann::json& extra_view) {
        nlohmann::json doc = nlohmann::json::parse(b.json());
        if (!extra_view.is_null()) {
            // "not an image" as a data URI (base64 of the 12 bytes).
            doc["buffers"].push_back({{"byteLength", 12}, {"uri", "data:application/octet-stream;base64,bm90IGFuIGltYWdl"}});
            doc["bufferViews"].push_back(extra_view);
            environment["bufferView"] = doc["bufferViews"].size() - 1;
        }
        doc["scenes"][0]["extras"] = {{"photonmap_environment", environment}};
        const std::string text = doc.dump();
        try {
            pm::Scene::load_from_memory({reinterpret_cast<const unsigned char*>(text.data()), text.size()},
                                        options_with(std::nullopt));
        } catch (const pm::SceneError& e) {
            EXPECT_NE(std::string(e.what()).find(e.where().element), std::string::npos) << e.what();
            return e.where().element;
        }
        return std::string("(loaded)");
    };
    const std::string env = "scenes[0].extras.photonmap_environment";
    EXPECT_EQ(element_of({{"radiance", {1.0, -2.0, 1.0}}}, nullptr), env + ".radiance[1]");
    EXPECT_EQ(element_of({{"radiance", {1.0, 1.0}}}, nullptr), env + ".radiance");
    EXPECT_EQ(element_of({{"bufferView", 7}}, nullptr), env + ".bufferView");
    EXPECT_EQ(element_of("sky", nullptr), env);
    nlohmann::json not_an_image = nlohmann::json::object();
    EXPECT_EQ(element_of(not_an_image, {{"buffer", 1}, {"byteLength", 12}}), env + ".bufferView");
}
