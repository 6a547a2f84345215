#include "camera_path.hpp"

#include <nlohmann/json.hpp>
#include <glm/geometric.hpp>

#include <gtest/gtest.h>

namespace {

pmd::Pose pose(glm::vec3 eye, float yfov = 0.8f) {
    pmd::Pose p;
    p.eye = eye;
    p.target = glm::vec3(0.0f);
    p.yfov = yfov;
    return p;
}

TEST(CameraPath, InterpolationPassesThroughEveryKeyframe) {
    const std::vector<pmd::Pose> keys = {pose({0, 0, 4}, 0.6f), pose({1, 0, 4}), pose({2, 1, 4}), pose({3, 0, 4}, 1.0f)};
    // frames - 1 a multiple of keys - 1: keyframes land on frames 0, 3, 6, 9.
    const auto frames = pmd::interpolate_keyframes(keys, 10);
    ASSERT_EQ(frames.size(), 10u);
    for (int k = 0; k < 4; ++k) {
        EXPECT_NEAR(glm::length(frames[std::size_t(3 * k)].eye - keys[std::size_t(k)].eye), 0.0f, 1e-5f) << k;
        EXPECT_NEAR(frames[std::size_t(3 * k)].yfov, keys[std::size_t(k)].yfov, 1e-6f);
    }
    // Between keys the curve is smooth: the step sizes change gradually.
    for (std::size_t i = 1; i + 1 < frames.size(); ++i) {
        const float a = glm::length(frames[i].eye - frames[i - 1].eye);
        const float b = glm::length(frames[i + 1].eye - frames[i].eye);
        EXPECT_LT(std::abs(a - b), 0.3f) << i;
    }
}

TEST(CameraPath, SingleKeyframeOrSingleFrame) {
    const auto a = pmd::interpolate_keyframes({pose({0, 0, 4})}, 5);
    ASSERT_EQ(a.size(), 5u);
    EXPECT_EQ(a[4].eye, a[0].eye);
    const auto b = pmd::interpolate_keyframes({pose({0, 0, 4}), pose({1, 0, 4})}, 1);
    ASSERT_EQ(b.size(), 1u);
    EXPECT_EQ(b[0].eye, glm::vec3(0, 0, 4));
}

TEST(CameraPath, ParsesKeyframesAndPosesAndRoundTrips) {
    const auto body = nlohmann::json::parse(R"({"keyframes": [{"eye": [0,0,3], "target": [0,0,0]},
                                                              {"eye": [1,0,3], "target": [0,0,0], "yfov": 0.5}],
                                                "frames": 8})");
    const pmd::CameraPath path = pmd::parse_camera_path(body, 100);
    ASSERT_EQ(path.poses.size(), 8u);
    EXPECT_FLOAT_EQ(path.poses.back().yfov, 0.5f);
    const pmd::CameraPath back = pmd::camera_path_from_json(pmd::to_json(path));
    ASSERT_EQ(back.poses.size(), 8u);
    for (std::size_t i = 0; i < 8; ++i) EXPECT_EQ(back.poses[i].eye, path.poses[i].eye);
}

TEST(CameraPath, RefusesMalformedBodies) {
    for (const char* text : {
             R"([])",
             R"({"frames": 3})",
             R"({"keyframes": [{"eye": [0,0,3], "target": [0,0,0]}]})",
             R"({"keyframes": [{"eye": [0,0,3], "target": [0,0,0]}], "frames": 0})",
             R"({"keyframes": [{"eye": [0,0,3], "target": [0,0,0]}], "frames": 1000})",
             R"({"keyframes": [{"eye": [0,0,3]}], "frames": 3})",
             R"({"keyframes": [{"eye": [0,0,3], "target": [0,0,3]}], "frames": 3})",
             R"({"keyframes": [{"eye": [0,0,3], "target": [0,0,0], "up": [0,0,1]}], "frames": 3})",
             R"({"poses": [{"eye": [0,0,"x"], "target": [0,0,0]}]})",
             R"({"poses": [{"eye": [0,0,3], "target": [0,0,0], "fov": 1}]})",
             R"({"poses": [{"eye": [0,0,3], "target": [0,0,0]}], "frames": 2})",
             R"({"poses": []})",
         }) {
        EXPECT_THROW(pmd::parse_camera_path(nlohmann::json::parse(text), 100), pmd::PathError) << text;
    }
}

} // namespace

namespace {

TEST(CameraPath, PosesOnlyRoundingAwayFromASceneCameraMatchIt) {
    const pm::Camera scene_cam = pm::Camera::look_at({0, 0, 3.9f}, {0, 0, 2.9f}, {0, 1, 0}, 0.686f);
    const std::vector<pm::Camera> cams = {pm::Camera::look_at({1, 0, 0}, {0, 0, 0}, {0, 1, 0}, 0.5f), scene_cam};
    // Same view, target elsewhere on the ray: rounding differs, the camera is the same.
    EXPECT_EQ(pmd::matching_camera(cams, pm::Camera::look_at({0, 0, 3.9f}, {0, 0, 0}, {0, 1, 0}, 0.686f)), 1u);
    EXPECT_FALSE(pmd::matching_camera(cams, pm::Camera::look_at({0, 0, 3.9f}, {0.001f, 0, 0}, {0, 1, 0}, 0.686f)));
    EXPECT_FALSE(pmd::matching_camera(cams, pm::Camera::look_at({0, 0, 3.9f}, {0, 0, 0}, {0, 1, 0}, 0.7f)));
    EXPECT_FALSE(pmd::matching_camera(cams, pm::Camera::look_at({0, 0, 3.9f}, {0, 0, 0}, {0, -1, 0}, 0.686f)));
    EXPECT_FALSE(pmd::matching_camera(cams, pm::Camera::look_at({0, 0, 3.8f}, {0, 0, 0}, {0, 1, 0}, 0.686f)));
}

} // namespace
