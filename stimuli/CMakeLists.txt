# Two libraries, as ozz-animation separates its runtime from its offline tools:
#
# plm_core (the runtime): quaternion, skeleton, clip and forward-kinematics
# maths, the mannequin, reading and writing stimulus-set files, and the layer
# every tool shares (errors, input files, the strict JSON reader, the portable
# random generator, SHA-256). An animation system links this and plm_metric_runtime.
set(PLM_CORE_SOURCES
  base64.cpp clip.cpp forward_kinematics.cpp input_file.cpp json_reader.cpp mannequin.cpp
  quaternion.cpp sha256.cpp skeleton.cpp stimulus_set.cpp)
# The public headers of the runtime, the only stimuli/ headers installed. None
# includes nlohmann/json, the BVH importer, baking or the procedural walkers.
set(PLM_CORE_PUBLIC_HEADERS
  clip.h forward_kinematics.h mannequin.h quaternion.h random.h result.h
  skeleton.h stimulus_set.h PARENT_SCOPE)

add_library(plm_core ${PLM_CORE_SOURCES})
target_include_directories(plm_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}> $<INSTALL_INTERFACE:include>)
# nlohmann-json is used inside the .cpp files only: consumers of the installed
# library need not have it. simdjson (large documents) is a shared library the
# installed static library links against (plmConfig.cmake finds it).
target_link_libraries(plm_core PUBLIC Eigen3::Eigen PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json> simdjson::simdjson)
set_target_properties(plm_core PROPERTIES EXPORT_NAME core)

# plm_stimuli (offline): BVH import, joint maps, retargeting, gait loops,
# plausibility checks, the procedural walkers, baking, motion-map images and
# the command-line conventions of the tools. Every other .cpp here but main.cpp.
file(GLOB PLM_STIMULI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM PLM_STIMULI_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
list(FILTER PLM_STIMULI_SOURCES EXCLUDE REGEX ".*_fuzz\\.cpp$")
foreach(src ${PLM_CORE_SOURCES})
  list(REMOVE_ITEM PLM_STIMULI_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/${src})
endforeach()

add_library(plm_stimuli ${PLM_STIMULI_SOURCES})
target_include_directories(plm_stimuli PUBLIC
  $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}> $<INSTALL_INTERFACE:include>)
target_include_directories(plm_stimuli PRIVATE ${STB_INCLUDE_DIR})
target_link_libraries(plm_stimuli PUBLIC plm_core Eigen3::Eigen nlohmann_json::nlohmann_json PRIVATE plm_version)
set_target_properties(plm_stimuli PROPERTIES EXPORT_NAME stimuli)

add_executable(plm-stimuli main.cpp)
# plm_plot draws the motion-map figures; the library itself draws none.
target_link_libraries(plm-stimuli PRIVATE plm_stimuli plm_plot plm_version CLI11::CLI11)

# plm_builtin_summary: the built-in set's summary (ids, styles, hash, walker
# metadata), written at build time by running the procedural generator
# (builtin/write_builtin_summary.cpp), so headless sessions on it generate no
# frames yet cannot drift from the set they name.
add_executable(write_builtin_summary builtin/write_builtin_summary.cpp)
target_link_libraries(write_builtin_summary PRIVATE plm_stimuli)
set(PLM_DEFAULT21_SUMMARY ${CMAKE_CURRENT_BINARY_DIR}/builtin/default21_summary.inc)
add_custom_command(OUTPUT ${PLM_DEFAULT21_SUMMARY}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/builtin
  COMMAND write_builtin_summary default21 ${PLM_DEFAULT21_SUMMARY}
  DEPENDS write_builtin_summary
  COMMENT "Baking the summary of the built-in set default21")
add_library(plm_builtin_summary builtin/builtin_summary.cpp ${PLM_DEFAULT21_SUMMARY})
target_include_directories(plm_builtin_summary PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/builtin)
target_link_libraries(plm_builtin_summary PUBLIC plm_core)
