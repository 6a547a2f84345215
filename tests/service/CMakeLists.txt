# Service tests. Unit tests of photonmapd's parts (gtest, label service), and
# the pytest suite against the real photonmapd process on 127.0.0.1 (label
# service), plus a short load test (labels service;load).
if(NOT TARGET photonmapd)
  message(STATUS "service tests: photonmapd is not built (PHOTONMAP_BUILD_SERVICE=OFF)")
  return()
endif()

find_package(GTest REQUIRED CONFIG)
add_executable(service_unit_tests
  test_camera_path.cpp
  test_map_cache.cpp
  test_query_params.cpp
  test_router_and_queue.cpp
)
target_link_libraries(service_unit_tests PRIVATE photonmapd_core GTest::gtest_main)
include(GoogleTest)
gtest_discover_tests(service_unit_tests PROPERTIES LABELS service DISCOVERY_TIMEOUT 60)

# A Python with pytest and requests (Debian: python3-pytest, python3-requests).
find_package(Python3 COMPONENTS Interpreter QUIET)
set(pm_service_python "")
foreach(py IN ITEMS ${Python3_EXECUTABLE} /usr/bin/python3)
  if(py AND EXISTS "${py}" AND NOT pm_service_python)
    execute_process(COMMAND "${py}" -c "import pytest, requests" RESULT_VARIABLE rc OUTPUT_QUIET ERROR_QUIET)
    if(rc EQUAL 0)
      set(pm_service_python "${py}")
    endif()
  endif()
endforeach()
if(NOT pm_service_python)
  message(STATUS "service tests: no Python with pytest and requests; the pytest suites are not registered")
  return()
endif()

set(pm_service_env
  PHOTONMAPD=$<TARGET_FILE:photonmapd>
  PHOTONMAP_CLI=$<TARGET_FILE:photonmap_cli>)

add_test(NAME service.pytest
  COMMAND ${pm_service_python} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}
          --ignore=${CMAKE_CURRENT_SOURCE_DIR}/test_progressive_stream.py
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(service.pytest PROPERTIES LABELS service TIMEOUT 600 ENVIRONMENT "${pm_service_env}")

# Progressive frames (streams, cancellation, converge) on their own, so that
# `ctest -L service -R progressive` runs them alone.
add_test(NAME service.progressive
  COMMAND ${pm_service_python} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_progressive_stream.py
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(service.progressive PROPERTIES LABELS service TIMEOUT 600 ENVIRONMENT "${pm_service_env}")

# The soak (~2 minutes): uploads, frames, paths, deletes, bad
# inputs and slow clients mixed; zero 5xx on valid requests, peak RSS budget.
add_test(NAME service.soak
  COMMAND ${pm_service_python} -m pytest -q -s -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_soak.py
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(service.soak PROPERTIES LABELS "service;soak" TIMEOUT 480
  ENVIRONMENT "${pm_service_env};PHOTONMAP_SOAK_SECONDS=120")

# The short load test: a few clients on a cached scene; zero errors and zero
# rebuilds, no timing assertions.
add_test(NAME service.load
  COMMAND ${pm_service_python} ${PROJECT_SOURCE_DIR}/tests/load/load_test.py
          --photonmapd $<TARGET_FILE:photonmapd> --clients 4 --requests 48 --duration 120
          --frames 12 --width 48 --height 48 --spp 4 --check
          --out ${CMAKE_CURRENT_BINARY_DIR}/load_test_ci.json
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(service.load PROPERTIES LABELS "service;load" TIMEOUT 300)
