# plm_stimuli: motion core, BVH import, retargeting, gait loops, procedural
# walkers, stimulus-set files. Every .cpp here but main.cpp is the library.
file(GLOB PLM_STIMULI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM PLM_STIMULI_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
list(FILTER PLM_STIMULI_SOURCES EXCLUDE REGEX ".*_fuzz\\.cpp$")

add_library(plm_stimuli ${PLM_STIMULI_SOURCES})
target_include_directories(plm_stimuli PUBLIC
  $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}> $<INSTALL_INTERFACE:include>)
target_include_directories(plm_stimuli PRIVATE ${STB_INCLUDE_DIR})
target_link_libraries(plm_stimuli PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json PRIVATE plm_version)

add_executable(plm-stimuli main.cpp)
# plm_plot draws the motion-map figures; the library itself draws none.
target_link_libraries(plm-stimuli PRIVATE plm_stimuli plm_plot plm_version CLI11::CLI11)
