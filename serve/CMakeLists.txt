# plm_serve: online studies (docs/plm-serve.md). The HTTP API in front of the
# lab's own plan, TrialScheduler and session databases (plm_experiment).
# plm-serve: main.cpp. The browser client is static files in web/.
include(GNUInstallDirs)
find_package(PkgConfig REQUIRED)
# Debian's cpp-httplib is a compiled library; its .pc carries the defines
# (OpenSSL, zlib, brotli support) the header must be compiled with.
pkg_check_modules(CPP_HTTPLIB IMPORTED_TARGET cpp-httplib)
if(NOT CPP_HTTPLIB_FOUND)
  # The rest of plm builds without it; scripts/setup installs it.
  message(WARNING "plm-serve is not built: cpp-httplib not found (apt-get install libcpp-httplib-dev, or scripts/setup)")
  return()
endif()

file(GLOB PLM_SERVE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM PLM_SERVE_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)

# zlib: the stimuli answer is gzip-compressed once at start-up (serve/gzip_body.h).
find_package(ZLIB REQUIRED)
add_library(plm_serve ${PLM_SERVE_SOURCES})
target_include_directories(plm_serve PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}>)
target_link_libraries(plm_serve
  PUBLIC plm_experiment plm_schema nlohmann_json::nlohmann_json PkgConfig::CPP_HTTPLIB Threads::Threads
  PRIVATE plm_version ZLIB::ZLIB)
# Where the client's files are when no --web is given: installed beside the
# binary (../share/plm/web), else the source tree's web/ (a build tree).
target_compile_definitions(plm_serve PRIVATE PLM_SERVE_SOURCE_WEB_DIR="${CMAKE_SOURCE_DIR}/web")

add_executable(plm-serve main.cpp)
target_link_libraries(plm-serve PRIVATE plm_serve plm_version CLI11::CLI11)

install(TARGETS plm-serve RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${CMAKE_SOURCE_DIR}/web/ DESTINATION ${CMAKE_INSTALL_DATADIR}/plm/web)
