# A separate project that uses the INSTALLED libphotonmap:
#   cmake --install <photonmap build> --prefix /opt/photonmap
#   cmake -S clients/cpp -B build-example -DCMAKE_PREFIX_PATH=/opt/photonmap
#   cmake --build build-example && build-example/example scene.gltf out.png
cmake_minimum_required(VERSION 3.25)
project(photonmap_example LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(photonmap REQUIRED)

add_executable(example main.cpp)
target_link_libraries(example PRIVATE photonmap::photonmap)
