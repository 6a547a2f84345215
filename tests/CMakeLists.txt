# filled in below

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/clients/CMakeLists.txt)
  add_subdirectory(clients)
endif()
