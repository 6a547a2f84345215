# glTF input validation: the Khronos glTF-Validator corpus, the Khronos sample
# models and hand-made bad inputs. Corpora that are not present are skipped.
find_package(GTest REQUIRED CONFIG)
find_package(nlohmann_json 3 REQUIRED CONFIG)

# The project's ../shared (where the corpora live beside a checkout), else /work/shared.
set(_shared_default "${PROJECT_SOURCE_DIR}/../shared")
if(NOT EXISTS "${_shared_default}/external")
  set(_shared_default "/work/shared")
endif()
set(PHOTONMAP_SHARED_DIR "${_shared_default}" CACHE PATH
    "Folder with external/gltf-validator, external/gltf-sample-assets, external/cornellbox-vinc3r and scenes/")

add_executable(validation_tests
  test_gltf_bad_inputs.cpp
  test_sample_gallery.cpp
  test_validator_corpus.cpp
)
target_link_libraries(validation_tests PRIVATE photonmap_internal nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(validation_tests PRIVATE
  PHOTONMAP_SHARED_DIR="${PHOTONMAP_SHARED_DIR}"
  PHOTONMAP_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
include(GoogleTest)
gtest_discover_tests(validation_tests PROPERTIES LABELS validation TIMEOUT 300 DISCOVERY_TIMEOUT 60)
