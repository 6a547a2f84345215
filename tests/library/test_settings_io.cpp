#include <photonmap/photonmap.hpp>

#include <gtest/gtest.h>

TEST(SettingsIo, JsonRoundTrips) {
    pm::PhotonSettings p;
    p.global_photons = 12345;
    p.caustics = pm::Toggle::off;
    p.global_radius = 0.125;
    const pm::PhotonSettings q = pm::photon_settings_from_json(pm::to_json(p));
    EXPECT_EQ(q.global_photons, 12345u);
    EXPECT_EQ(q.caustics, pm::Toggle::off);
    EXPECT_DOUBLE_EQ(q.global_radius, 0.125);
    pm::RenderSettings r;
    r.spp = 9;
    EXPECT_EQ(pm::render_settings_from_json(pm::to_json(r)).spp, 9);
}

TEST(SettingsIo, UnknownKeysAndBadValuesNameTheKey) {
    try {
        pm::photon_settings_from_json(R"({"global_photon": 5})");
        FAIL();
    } catch (const pm::SettingsError& e) {
        EXPECT_NE(std::string(e.what()).find("global_photon"), std::string::npos);
    }
    pm::RenderSettings r;
    try {
        pm::set_field(r, "width", "12x");
        FAIL();
    } catch (const pm::SettingsError& e) {
        EXPECT_NE(std::string(e.what()).find("width"), std::string::npos) << e.what();
    }
    EXPECT_FALSE(pm::set_field(r, "no_such_field", "1"));
    pm::PhotonSettings p;
    EXPECT_THROW(pm::set_field(p, "caustics", "maybe"), pm::SettingsError);
}

TEST(SettingsIo, ValidationRejectsOutOfRange) {
    pm::RenderSettings r;
    r.width = 0;
    EXPECT_THROW(pm::validate(r), pm::SettingsError);
    pm::PhotonSettings p;
    p.global_radius = 0.0;
    EXPECT_THROW(pm::validate(p), pm::SettingsError);
}
