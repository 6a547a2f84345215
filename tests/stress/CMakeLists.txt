# The stress suite: nasty scenes, analytic checks, bounded in time.
# Quick cases are labelled `stress`; slow ones (test suites named *Slow) are
# labelled `stress;slow`. All of them run in CI.
find_package(GTest REQUIRED CONFIG)
find_package(nlohmann_json 3 REQUIRED CONFIG)

add_executable(stress_tests
  test_furnace.cpp
  test_point_in_sphere.cpp
  test_grazing.cpp
  test_scale.cpp
  test_glass.cpp
  test_mirrors.cpp
  test_degenerate.cpp
  test_photon_map_edges.cpp
  test_photon_map_memory.cpp
  test_extreme_values.cpp
  test_light_power.cpp
)
target_link_libraries(stress_tests PRIVATE photonmap_internal nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(stress_tests PRIVATE PHOTONMAP_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")

include(GoogleTest)
# Tests are listed at configure time (gtest_add_tests scans the TEST macros) so
# that a list-valued LABELS can be set, which gtest_discover_tests cannot do.
# TIMEOUT turns a hang into a failure; no test asserts its own run time (timings
# belong in bench/, and a loaded machine made such bounds fail at random).
gtest_add_tests(TARGET stress_tests TEST_LIST stress_cases)
foreach(name IN LISTS stress_cases)
  if(name MATCHES "Slow\\.")
    set_tests_properties(${name} PROPERTIES LABELS "stress;slow" TIMEOUT 300)
  else()
    set_tests_properties(${name} PROPERTIES LABELS stress TIMEOUT 120)
  endif()
endforeach()

# The library and stress suites under ASan/UBSan, in their own build (slow to
# build: label sanitize). Not registered inside that sanitized build itself.
if(NOT PHOTONMAP_SANITIZE)
  add_test(NAME sanitize COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_sanitized.sh)
  set_tests_properties(sanitize PROPERTIES LABELS sanitize TIMEOUT 3600)
endif()
