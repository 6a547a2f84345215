# libFuzzer targets. They are built only by a separate clang
# configure with -DPHOTONMAP_FUZZ=ON (tests/fuzz/run_fuzzers.sh configures
# build-fuzz with -fsanitize=fuzzer-no-link,address,undefined for everything
# and links these with -fsanitize=fuzzer). The normal build registers that
# script with CTest (label fuzz); it is skipped when clang is missing.
option(PHOTONMAP_FUZZ "Build the libFuzzer targets (clang only)" OFF)

if(PHOTONMAP_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "PHOTONMAP_FUZZ needs clang (libFuzzer): configure with CXX=clang++")
  endif()
  find_package(nlohmann_json 3 REQUIRED CONFIG)

  # Over pm::Scene::load_from_memory (and a tiny build + render of what loads).
  add_executable(fuzz_gltf_loader fuzz_gltf_loader.cpp)
  target_link_libraries(fuzz_gltf_loader PRIVATE photonmap)
  target_link_options(fuzz_gltf_loader PRIVATE -fsanitize=fuzzer)

  # Over photonmapd's query parsing, compiled from the service's own source.
  if(EXISTS ${PROJECT_SOURCE_DIR}/service/src/query_params.cpp)
    add_executable(fuzz_query_parser fuzz_query_parser.cpp ${PROJECT_SOURCE_DIR}/service/src/query_params.cpp
    ${PROJECT_SOURCE_DIR}/service/src/scene_lighting.cpp)
    target_include_directories(fuzz_query_parser PRIVATE ${PROJECT_SOURCE_DIR}/service/src)
    target_link_libraries(fuzz_query_parser PRIVATE photonmap)
    target_link_options(fuzz_query_parser PRIVATE -fsanitize=fuzzer)
  endif()

  # Writes the loader's seed scenes (glTF and GLB) with the tests' GltfBuilder.
  add_executable(fuzz_seed_corpus write_seed_corpus.cpp)
  target_link_libraries(fuzz_seed_corpus PRIVATE photonmap nlohmann_json::nlohmann_json)
  return()
endif()

add_test(NAME fuzz COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzers.sh)
# 77: clang is not installed. FUZZ_SECONDS (default 60) bounds each fuzzer.
set_tests_properties(fuzz PROPERTIES LABELS fuzz SKIP_RETURN_CODE 77 TIMEOUT 2400)
