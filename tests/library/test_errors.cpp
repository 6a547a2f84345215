// Errors carry their facts as fields: SettingsError the field at fault,
// SceneError the file and the element, so callers (the service's 400/422
// bodies, the CLI) never parse what().
#include <photonmap/error.hpp>
#include <photonmap/scene.hpp>
#include <photonmap/settings.hpp>
#include <photonmap/settings_io.hpp>

#include <gtest/gtest.h>

#include <string>

namespace {

template <class F>
pm::SettingsError settings_error(F&& f) {
    try {
        f();
    } catch (const pm::SettingsError& e) {
        return e;
    }
    ADD_FAILURE() << "no SettingsError";
    return pm::SettingsError("");
}

TEST(ErrorFields, SettingsErrorNamesTheField) {
    EXPECT_EQ(settings_error([] { pm::validate(pm::RenderSettings{.spp = 0}); }).field(), "spp");
    EXPECT_EQ(settings_error([] { pm::validate(pm::PhotonSettings{.global_radius = 2.0}); }).field(), "global_radius");
    pm::RenderSettings r;
    EXPECT_EQ(settings_error([&] { pm::set_field(r, "width", "wide"); }).field(), "width");
    EXPECT_EQ(settings_error([] { pm::photon_settings_from_json(R"({"bogus": 1})"); }).field(), "bogus");
    pm::PhotonSettings p;
    EXPECT_EQ(settings_error([&] { pm::set_field(p, "caustics", "maybe"); }).field(), "caustics");
}

TEST(ErrorFields, SceneErrorNamesFileAndElement) {
    try {
        pm::Scene::load("/nonexistent/box.gltf");
        FAIL();
    } catch (const pm::SceneError& e) {
        EXPECT_EQ(e.where().file, "/nonexistent/box.gltf");
    }
    // An accessor index past the end: the validator names the JSON path.
    const std::string bad = R"({"asset": {"version": "2.0"},
        "meshes": [{"primitives": [{"attributes": {"POSITION": 5}}]}]})";
    pm::LoadOptions o;
    o.source_name = "upload.gltf";
    try {
        pm::Scene::load_from_memory({reinterpret_cast<const unsigned char*>(bad.data()), bad.size()}, o);
        FAIL();
    } catch (const pm::SceneError& e) {
        EXPECT_EQ(e.where().file, "upload.gltf");
        EXPECT_NE(e.where().element.find("meshes"), std::string::npos) << e.where().element << " / " << e.what();
        EXPECT_NE(std::string(e.what()).find(e.where().element), std::string::npos);
    }
}

} // namespace
