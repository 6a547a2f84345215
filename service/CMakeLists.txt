# photonmapd: the HTTP render service (docs/service.md, docs/api.md).
find_package(PkgConfig REQUIRED)
# No CMake config ships with Debian's httplib; its .pc adds the SSL/zlib/brotli
# defines without which the compiled library's class layouts differ (segfault).
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(OpenSSL REQUIRED)
find_package(nlohmann_json 3 REQUIRED CONFIG)
find_package(Threads REQUIRED)

# Everything but the HTTP front end, so unit tests link it without httplib.
add_library(photonmapd_core STATIC
  src/api_error.cpp
  src/auth_tokens.cpp
  src/connection_pool.cpp
  src/content_hash.cpp
  src/frame_job.cpp
  src/progressive_job.cpp
  src/gltf_precheck.cpp
  src/log_text.cpp
  src/map_cache.cpp
  src/metrics.cpp
  src/path_store.cpp
  src/query_params.cpp
  src/render_queue.cpp
  src/request_cost.cpp
  src/router.cpp
  src/scene_builder.cpp
  src/scene_lighting.cpp
  src/scene_loader.cpp
  src/scene_resource.cpp
  src/scene_store.cpp
  src/service_config.cpp
  src/tenants.cpp
  src/handlers/frame_handlers.cpp
  src/handlers/ops_handlers.cpp
  src/handlers/path_handlers.cpp
  src/handlers/scene_handlers.cpp
)
target_include_directories(photonmapd_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(photonmapd_core
  PUBLIC photonmap nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE OpenSSL::Crypto)
target_compile_options(photonmapd_core PRIVATE -Wall -Wextra)

# The one translation unit that includes httplib.h is http_server.cpp.
add_executable(photonmapd src/main.cpp src/http_server.cpp src/web_dir.cpp)
target_link_libraries(photonmapd PRIVATE photonmapd_core PkgConfig::HTTPLIB)
target_compile_options(photonmapd PRIVATE -Wall -Wextra)
# The viewer: installed under share/, found relative to the binary (web_dir.cpp);
# the source tree's copy serves a build-tree photonmapd.
target_compile_definitions(photonmapd PRIVATE
  PHOTONMAP_SOURCE_WEB_DIR="${PROJECT_SOURCE_DIR}/clients/web"
  PHOTONMAP_INSTALL_WEB_DIR="${CMAKE_INSTALL_DATADIR}/photonmap/web")
# Installed programs find libphotonmap.so in <prefix>/lib without LD_LIBRARY_PATH.
set_target_properties(photonmapd PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

install(TARGETS photonmapd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/clients/web/ DESTINATION ${CMAKE_INSTALL_DATADIR}/photonmap/web)
