# Scale-out tests (label scaleout): a real haproxy (Debian package, installed
# by scripts/install-deps.sh) and three real photonmapd on 127.0.0.1 sharing a
# data directory. About 15 s; skipped (not failed) without haproxy.
if(NOT TARGET photonmapd)
  return()
endif()
find_package(Python3 COMPONENTS Interpreter QUIET)
set(pm_scaleout_python "")
foreach(py IN ITEMS ${Python3_EXECUTABLE} /usr/bin/python3)
  if(py AND EXISTS "${py}" AND NOT pm_scaleout_python)
    execute_process(COMMAND "${py}" -c "import pytest, requests" RESULT_VARIABLE rc OUTPUT_QUIET ERROR_QUIET)
    if(rc EQUAL 0)
      set(pm_scaleout_python "${py}")
    endif()
  endif()
endforeach()
if(NOT pm_scaleout_python)
  message(STATUS "scale-out tests: no Python with pytest and requests")
  return()
endif()
add_test(NAME scaleout.pytest
  COMMAND ${pm_scaleout_python} -m pytest -q -s -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(scaleout.pytest PROPERTIES LABELS scaleout TIMEOUT 600
  ENVIRONMENT "PHOTONMAPD=$<TARGET_FILE:photonmapd>")
