find_package(embree 3 REQUIRED CONFIG)
find_package(OpenEXR 3 REQUIRED CONFIG)
find_package(TinyGLTF REQUIRED CONFIG)
find_package(glm REQUIRED CONFIG)
find_package(TBB REQUIRED CONFIG)
find_package(nlohmann_json 3 REQUIRED CONFIG)
find_package(OpenMP REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)

# FLANN's C++ API is header-only; linking its CMake targets would pull a
# whole static archive into every binary (TOOLCHAIN.md).
add_library(pm_flann INTERFACE)
target_link_libraries(pm_flann INTERFACE PkgConfig::LZ4 OpenMP::OpenMP_CXX)

add_library(photonmap SHARED
  src/camera/camera_path.cpp
  src/core/json_scan.cpp
  src/cost/cost_model.cpp
  src/cost/work_profile.cpp
  src/core/names.cpp
  src/geometry/embree_scene.cpp
  src/gltf/glb_container.cpp
  src/gltf/gltf_accessor.cpp
  src/gltf/gltf_accessor_data.cpp
  src/gltf/gltf_builder_input.cpp
  src/gltf/gltf_environment.cpp
  src/gltf/gltf_image_check.cpp
  src/gltf/gltf_input.cpp
  src/gltf/gltf_instances.cpp
  src/gltf/gltf_instanced_triangles.cpp
  src/gltf/gltf_loader.cpp
  src/gltf/gltf_model.cpp
  src/gltf/gltf_tangents.cpp
  src/gltf/gltf_textures.cpp
  src/gltf/gltf_uri.cpp
  src/gltf/gltf_validate_animations.cpp
  src/gltf/gltf_validate_materials.cpp
  src/gltf/gltf_validate_meshes.cpp
  src/gltf/gltf_validate_nodes.cpp
  src/gltf/gltf_validate_resources.cpp
  src/gltf/gltf_validate_root.cpp
  src/gltf/gltf_validation.cpp
  src/gltf/gltf_validation_context.cpp
  src/gltf/material_mapping.cpp
  src/gltf/scene_load.cpp
  src/image/exr.cpp
  src/image/hdr_image.cpp
  src/image/image_metrics.cpp
  src/image/png.cpp
  src/image/regions.cpp
  src/photons/irradiance_points.cpp
  src/photons/kd_tree.cpp
  src/photons/map_caches.cpp
  src/photons/photon_maps.cpp
  src/photons/photon_store.cpp
  src/photons/photon_tracer.cpp
  src/photons/radiance_estimate.cpp
  src/photons/record_cache.cpp
  src/render/aux_layers.cpp
  src/render/environment_direct.cpp
  src/render/frame_sampler.cpp
  src/render/integrator.cpp
  src/render/integrator_cache.cpp
  src/render/lookup_memo.cpp
  src/render/noise_probes.cpp
  src/render/photon_map_error.cpp
  src/render/render.cpp
  src/render/progressive.cpp
  src/scene/effects_analysis.cpp
  src/scene/finalize_scene.cpp
  src/scene/medium_probe.cpp
  src/scene/environment_light.cpp
  src/scene/environment_map.cpp
  src/shading/ggx_albedo.cpp
  src/shading/gltf_bsdf.cpp
  src/scene/light_sampling.cpp
  src/scene/material.cpp
  src/scene/material_hit_filter.cpp
  src/scene/scene.cpp
  src/settings/quality.cpp
  src/settings/settings_json.cpp
  src/settings/validate.cpp
  src/shading/texture.cpp
)
add_library(photonmap::photonmap ALIAS photonmap)
set_target_properties(photonmap PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION 0)
target_include_directories(photonmap PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(photonmap
  PUBLIC glm::glm
  PRIVATE embree OpenEXR::OpenEXR TinyGLTF::TinyGLTF TBB::tbb pm_flann PkgConfig::STB nlohmann_json::nlohmann_json)
target_compile_options(photonmap PRIVATE -Wall -Wextra -Wno-unused-parameter)

# Tests reach internal headers through this target.
add_library(photonmap_internal INTERFACE)
target_include_directories(photonmap_internal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(photonmap_internal INTERFACE photonmap TBB::tbb)

add_executable(photonmap_cli cli/main.cpp cli/arguments.cpp cli/interrupt.cpp cli/output_paths.cpp
  cli/progress_bar.cpp cli/scene_report.cpp cli/scene_flags.cpp)
set_target_properties(photonmap_cli PROPERTIES OUTPUT_NAME photonmap)
target_link_libraries(photonmap_cli PRIVATE photonmap)
# The installed CLI finds libphotonmap.so in <prefix>/lib without LD_LIBRARY_PATH.
set_target_properties(photonmap_cli PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

# Install: library, headers, CLI and a CMake package for find_package(photonmap).
include(CMakePackageConfigHelpers)
install(TARGETS photonmap EXPORT photonmapTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS photonmap_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/photonmap DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT photonmapTargets NAMESPACE photonmap::
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/photonmap)
configure_package_config_file(cmake/photonmapConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/photonmapConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/photonmap)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/photonmapConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/photonmapConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/photonmapConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/photonmap)
