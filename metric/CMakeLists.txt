# plm_metric: distance components, shaping, alignment, fitting, metric files.
# Every .cpp here but main.cpp is the library; main.cpp becomes plm-fit.
file(GLOB PLM_METRIC_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM PLM_METRIC_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)

add_library(plm_metric ${PLM_METRIC_SOURCES})
target_include_directories(plm_metric PUBLIC
  $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}> $<INSTALL_INTERFACE:include>)
target_link_libraries(plm_metric
  PUBLIC plm_stimuli Eigen3::Eigen nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE plm_plot plm_version)

add_executable(plm-fit main.cpp)
target_link_libraries(plm-fit PRIVATE plm_metric plm_plot plm_version CLI11::CLI11)
