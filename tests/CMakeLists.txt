# Every suite registers itself with CTest; labels: library, validation,
# service, clients, browser, stress, slow, scaleout, deploy, accuracy, quickstart.
# The Python that runs the pytest suites (tests/cli, tests/clients).
set(PHOTONMAP_CLIENTS_PYTHON "" CACHE FILEPATH
    "Python >= 3.11 with pytest (and selenium for the browser test); empty: search")
find_package(Python3 COMPONENTS Interpreter QUIET)

# The first candidate that imports `modules` (Debian's /usr/bin/python3 has
# python3-pytest and python3-selenium; a pyenv/venv python on PATH may not).
function(pm_find_python out modules)
  set(candidates ${PHOTONMAP_CLIENTS_PYTHON} ${Python3_EXECUTABLE} /usr/bin/python3)
  foreach(py IN LISTS candidates)
    if(NOT py OR NOT EXISTS "${py}")
      continue()
    endif()
    execute_process(COMMAND "${py}" -c "import sys; assert sys.version_info >= (3, 11); import ${modules}"
                    RESULT_VARIABLE rc OUTPUT_QUIET ERROR_QUIET)
    if(rc EQUAL 0)
      set(${out} "${py}" PARENT_SCOPE)
      return()
    endif()
  endforeach()
  set(${out} "" PARENT_SCOPE)
endfunction()

add_subdirectory(library)
add_subdirectory(layers)
add_subdirectory(cli)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/clients/CMakeLists.txt)
  add_subdirectory(clients)
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/stress/CMakeLists.txt)
  add_subdirectory(stress)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/CMakeLists.txt)
  add_subdirectory(fuzz)
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/service/CMakeLists.txt)
  add_subdirectory(service)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/validation/CMakeLists.txt)
  add_subdirectory(validation)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/scaleout/CMakeLists.txt)
  add_subdirectory(scaleout)
endif()
include(${CMAKE_CURRENT_SOURCE_DIR}/deploy.cmake)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/accuracy/CMakeLists.txt)
  add_subdirectory(accuracy)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/quickstart/CMakeLists.txt)
  add_subdirectory(quickstart)
endif()
