# Two libraries, as ozz-animation separates its runtime from its offline tools:
#
# plm_metric_runtime: what an animation system links to compare poses and
# clips the way people do: distance components, shaping, clip alignment,
# features, metric evaluation and reading/writing metric files. Links only
# plm_core (no BVH import, retargeting, baking, procedural walkers, fitting,
# figures or JSON in its public headers).
set(PLM_METRIC_RUNTIME_SOURCES
  clip_alignment.cpp coarse_codes.cpp components.cpp features.cpp frame_features.cpp frame_index.cpp
  frame_metric.cpp metric.cpp metric_file.cpp shaping.cpp)
# What the install copies: coarse_codes.h and the float kernels are internal.
set(PLM_METRIC_RUNTIME_PUBLIC_HEADERS
  clip_alignment.h components.h features.h frame_features.h frame_index.h frame_metric.h metric.h
  shaping.h)
set(PLM_METRIC_RUNTIME_PUBLIC_HEADERS ${PLM_METRIC_RUNTIME_PUBLIC_HEADERS} PARENT_SCOPE)

add_library(plm_metric_runtime ${PLM_METRIC_RUNTIME_SOURCES})
target_include_directories(plm_metric_runtime PUBLIC
  $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}> $<INSTALL_INTERFACE:include>)
target_link_libraries(plm_metric_runtime PUBLIC plm_core Eigen3::Eigen Threads::Threads
  PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
set_target_properties(plm_metric_runtime PROPERTIES EXPORT_NAME metric)

# plm_metric (offline): cell tables, the difference and choice fits, NNLS,
# bootstraps, reports, fit figures and motion-map files. Every other .cpp
# here but main.cpp; main.cpp becomes plm-fit.
file(GLOB PLM_METRIC_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM PLM_METRIC_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
foreach(src ${PLM_METRIC_RUNTIME_SOURCES})
  list(REMOVE_ITEM PLM_METRIC_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/${src})
endforeach()

add_library(plm_metric ${PLM_METRIC_SOURCES})
target_include_directories(plm_metric PUBLIC
  $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}> $<INSTALL_INTERFACE:include>)
target_link_libraries(plm_metric
  PUBLIC plm_metric_runtime plm_stimuli Eigen3::Eigen nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE plm_plot plm_version)

add_executable(plm-fit main.cpp)
target_link_libraries(plm-fit PRIVATE plm_metric plm_plot plm_version CLI11::CLI11)
