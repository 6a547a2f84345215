find_package(GTest REQUIRED CONFIG)
find_package(nlohmann_json 3 REQUIRED CONFIG)

add_executable(library_tests
  test_analytic_plane.cpp
  test_cornell_reference.cpp
  test_cost_model.cpp
  test_determinism.cpp
  test_effects.cpp
  test_gltf_bsdf.cpp
  test_gltf_instancing.cpp
  test_gltf_orientation.cpp
  test_glossy_environment_mis.cpp
  test_glossy_mis.cpp
  test_json_scan.cpp
  test_energy.cpp
  test_frame_error.cpp
  test_environment_light.cpp
  test_environment_sampling.cpp
  test_kd_tree.cpp
  test_layer_table.cpp
  test_lookup_memo.cpp
  test_media.cpp
  test_photon_codes.cpp
  test_progressive.cpp
  test_record_cache.cpp
  test_render_region.cpp
  test_russian_roulette.cpp
  test_sampling.cpp
  test_settings_io.cpp
  test_textures.cpp
  test_winding.cpp
  test_tonemap.cpp
  test_unlit.cpp
  test_errors.cpp
)
target_link_libraries(library_tests PRIVATE photonmap_internal nlohmann_json::nlohmann_json GTest::gtest_main)
# The corpora beside the checkout (../shared), else /work/shared (as tests/validation).
set(_pm_shared "${PROJECT_SOURCE_DIR}/../shared")
if(NOT EXISTS "${_pm_shared}/external")
  set(_pm_shared "/work/shared")
endif()
target_compile_definitions(library_tests PRIVATE PHOTONMAP_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes"
  PHOTONMAP_SHARED_DIR="${_pm_shared}")
include(GoogleTest)
gtest_discover_tests(library_tests PROPERTIES LABELS library DISCOVERY_TIMEOUT 60)
