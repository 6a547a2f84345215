# Every suite registers itself with CTest; labels: library, validation,
# service, clients, browser, stress, slow, scaleout, deploy.
add_subdirectory(library)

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
