cmake_minimum_required(VERSION 3.25)
project(plm VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

option(PLM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(PLM_BUILD_TESTS "Build the tests" ON)
option(PLM_BUILD_BENCHMARKS "Build the benchmarks" ON)
option(PLM_BUILD_GUI "Build the OpenGL front end of plm-experiment" ON)
# The sanitizer pass of scripts/test runs neither (minutes under ASan, and the
# browser's and Mesa's own code is not ours), so it need not compile them.
option(PLM_BUILD_E2E_TESTS "Build the end-to-end, browser and load tests" ON)
option(PLM_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
# Unity builds (CMake's, batches of 8 sources per target): the headers
# (Eigen, nlohmann/json, gtest, httplib) are parsed once per batch instead of
# once per file, which is most of a clean build's CPU. scripts/test turns it
# on; incremental builds are faster without. A name two sources of one target
# both define (an anonymous-namespace helper, a file-scope constant) is a
# redefinition here: such helpers go into a shared header.
option(PLM_UNITY_BUILD "Build in unity batches (clean builds, CI)" OFF)
if(PLM_UNITY_BUILD)
  set(CMAKE_UNITY_BUILD ON)
endif()

add_compile_options(-Wall -Wextra)
# GCC 12 reports false -Wrestrict positives inside std::string at -O2 (GCC bug 105329).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_compile_options(-Wno-restrict)
endif()
if(PLM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
# Large JSON documents (stimulus sets) parse through simdjson: stimuli/json_reader.cpp.
find_package(simdjson CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(Threads REQUIRED)
find_path(STB_INCLUDE_DIR stb_image_write.h PATH_SUFFIXES stb REQUIRED)
if(PLM_BUILD_GUI)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(GLFW3 REQUIRED IMPORTED_TARGET glfw3)
  pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
  pkg_check_modules(X11 REQUIRED IMPORTED_TARGET x11)  # the render thread's own X connection
endif()
# Figures (plot/): cairo draws PDF and PNG, fontconfig finds DejaVu Sans.
find_package(PkgConfig REQUIRED)
pkg_check_modules(PLM_CAIRO REQUIRED cairo fontconfig)

# The git revision the build comes from, for the provenance of every output
# ("unknown" outside a checkout, "-dirty" when files were changed). CMake
# re-runs when HEAD moves, so a commit updates the recorded revision.
set(PLM_GIT_REVISION "unknown")
find_package(Git QUIET)
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --short=12 HEAD WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
    OUTPUT_VARIABLE plm_rev OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE plm_rev_rc ERROR_QUIET)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --git-dir WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
    OUTPUT_VARIABLE plm_git_dir OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(plm_rev_rc EQUAL 0 AND plm_rev)
    set(PLM_GIT_REVISION "${plm_rev}")
    execute_process(COMMAND ${GIT_EXECUTABLE} diff --quiet HEAD -- WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
      RESULT_VARIABLE plm_dirty ERROR_QUIET)
    if(NOT plm_dirty EQUAL 0)
      string(APPEND PLM_GIT_REVISION "-dirty")
    endif()
    get_filename_component(plm_git_dir "${plm_git_dir}" ABSOLUTE BASE_DIR ${CMAKE_SOURCE_DIR})
    if(EXISTS "${plm_git_dir}/HEAD")
      set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${plm_git_dir}/HEAD")
    endif()
    if(EXISTS "${plm_git_dir}/logs/HEAD")
      set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${plm_git_dir}/logs/HEAD")
    endif()
  endif()
endif()

# Version string recorded in session databases and metric files.
configure_file(cmake/version.h.in ${CMAKE_BINARY_DIR}/generated/plm/version.h @ONLY)
add_library(plm_version INTERFACE)
target_include_directories(plm_version INTERFACE $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/generated>)

# One library per top-level folder; headers sit beside sources and are
# included as "stimuli/clip.h", "metric/metric.h", ...
foreach(dir stimuli plot schema metric analysis experiment serve)
  if(EXISTS ${CMAKE_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

if(PLM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# Installation: the runtime libraries (plm_core, plm_metric_runtime), their
# public headers only, the tools and a CMake package, so another project can
# write find_package(plm) and link plm::metric (see examples/). The offline
# libraries are the tools' insides and are not installed.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS plm_core plm_metric_runtime EXPORT plmTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
list(TRANSFORM PLM_CORE_PUBLIC_HEADERS PREPEND ${CMAKE_SOURCE_DIR}/stimuli/)
list(TRANSFORM PLM_METRIC_RUNTIME_PUBLIC_HEADERS PREPEND ${CMAKE_SOURCE_DIR}/metric/)
install(FILES ${PLM_CORE_PUBLIC_HEADERS} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/stimuli)
install(FILES ${PLM_METRIC_RUNTIME_PUBLIC_HEADERS} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/metric)
install(FILES ${CMAKE_BINARY_DIR}/generated/plm/version.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/plm)
foreach(tool plm-stimuli plm-experiment plm-analyze plm-fit)
  if(TARGET ${tool})
    install(TARGETS ${tool} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
endforeach()
install(EXPORT plmTargets NAMESPACE plm:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/plm)
configure_package_config_file(cmake/plmConfig.cmake.in ${CMAKE_BINARY_DIR}/plmConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/plm)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/plmConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/plmConfig.cmake ${CMAKE_BINARY_DIR}/plmConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/plm)
