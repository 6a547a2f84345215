# End-to-end accuracy tests through the public API: scenes with
# independent references held by region, and closed-form answers (a GGX
# highlight, mixed-material and diffuse furnaces). Label `accuracy`; all fast.
find_package(GTest REQUIRED CONFIG)
find_package(nlohmann_json 3 REQUIRED CONFIG)

add_executable(accuracy_tests
  test_dielectric_base.cpp
  test_caustic_cache.cpp
  test_diffuse_furnace.cpp
  test_frame_error_honesty.cpp
  test_glossy_highlight.cpp
  test_media.cpp
  test_mixed_furnace.cpp
  test_normal_mapped_gather.cpp
  test_progressive_consistency.cpp
  test_refraction.cpp
  test_two_sided_plane.cpp
  test_reference_scenes.cpp
)
target_link_libraries(accuracy_tests PRIVATE photonmap nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(accuracy_tests PRIVATE PHOTONMAP_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
include(GoogleTest)
gtest_discover_tests(accuracy_tests PROPERTIES LABELS accuracy DISCOVERY_TIMEOUT 60)
