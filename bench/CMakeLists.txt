add_executable(accuracy_vs_time accuracy_vs_time.cpp bench_grid.cpp)
target_link_libraries(accuracy_vs_time PRIVATE photonmap)

# CI smoke: tiny grid at 128x128; fails unless error falls as photons grow.
if(PHOTONMAP_BUILD_TESTS)
  add_test(NAME bench_smoke
    COMMAND accuracy_vs_time --smoke
      --scene ${PROJECT_SOURCE_DIR}/scenes/cornell-glass/cornell-glass.gltf
      --reference ${PROJECT_SOURCE_DIR}/scenes/cornell-glass/reference.exr
      --regions ${PROJECT_SOURCE_DIR}/scenes/cornell-glass/regions.json
      --out ${CMAKE_BINARY_DIR}/bench_smoke.csv)
  set_tests_properties(bench_smoke PROPERTIES LABELS "bench" TIMEOUT 600)
endif()

# The performance benchmark (cold, cached, orbit, raw Embree / bare
# FLANN ratios, thread scaling, bytes per photon); --json for the record.
find_package(embree 3 REQUIRED CONFIG)
add_executable(perf_bench perf_bench.cpp)
target_link_libraries(perf_bench PRIVATE photonmap_internal embree pm_flann)
# CI smoke: every section at 32x32 with a 3-pose orbit. Fails on a non-zero
# exit or when a bitwise check (cached == cold, warm orbit pose == fresh
# maps) prints 0.
if(PHOTONMAP_BUILD_TESTS)
  add_test(NAME perf_bench_smoke
    COMMAND perf_bench --scene ${PROJECT_SOURCE_DIR}/scenes/cornell-glass/cornell-glass.gltf
      --reference ${PROJECT_SOURCE_DIR}/scenes/cornell-glass/reference.exr
      --quality preview --size 32 --orbit 3 --json ${CMAKE_BINARY_DIR}/perf_bench_smoke.json)
  set_tests_properties(perf_bench_smoke PROPERTIES LABELS "bench" TIMEOUT 600
    FAIL_REGULAR_EXPRESSION "_bitwise +0")
endif()

# Load time of one glTF/GLB (docs/gltf-mapping.md: one JSON parse per load).
add_executable(load_bench load_bench.cpp)
target_link_libraries(load_bench PRIVATE photonmap)

# Measured runs for the cost model and the frames' error estimates
# (bench/fit_cost_model.py fits and checks them; docs/cost-model.md).
find_package(nlohmann_json 3 REQUIRED CONFIG)
add_executable(cost_grid cost_grid.cpp)
target_link_libraries(cost_grid PRIVATE photonmap nlohmann_json::nlohmann_json)
if(PHOTONMAP_BUILD_TESTS)
  add_test(NAME cost_grid_smoke
    COMMAND cost_grid --smoke --scene ${PROJECT_SOURCE_DIR}/scenes/cornell-glass/cornell-glass.gltf
      --json ${CMAKE_BINARY_DIR}/cost_grid_smoke.json)
  set_tests_properties(cost_grid_smoke PROPERTIES LABELS "bench" TIMEOUT 300)
endif()

# Progressive photon mapping against a reference: error (raw and net of the
# reference's noise) after every pass, and region means with standard errors.
add_executable(progressive_bench progressive_bench.cpp)
target_link_libraries(progressive_bench PRIVATE photonmap nlohmann_json::nlohmann_json)
