# plm_experiment: the study runner without OpenGL (config, plan, scheduler,
# observers, session log, headless runner, the application logic).
# plm_experiment_gl: the window front end in gl/ (when PLM_BUILD_GUI).
# plm-experiment: main.cpp.
file(GLOB PLM_EXPERIMENT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM PLM_EXPERIMENT_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)

add_library(plm_experiment ${PLM_EXPERIMENT_SOURCES})
target_include_directories(plm_experiment PUBLIC
  $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}> $<INSTALL_INTERFACE:include>)
target_link_libraries(plm_experiment
  PUBLIC plm_stimuli plm_schema nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE plm_version)
option(PLM_EXPERIMENT_WITH_METRIC "Observers may use fitted metric files (links plm_metric)" ON)
if(TARGET plm_metric AND PLM_EXPERIMENT_WITH_METRIC)
  target_link_libraries(plm_experiment PRIVATE plm_metric)
  target_compile_definitions(plm_experiment PRIVATE PLM_HAVE_METRIC=1)
endif()

file(GLOB PLM_EXPERIMENT_GL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/gl/*.cpp)
if(PLM_BUILD_GUI AND PLM_EXPERIMENT_GL_SOURCES)
  add_library(plm_experiment_gl ${PLM_EXPERIMENT_GL_SOURCES})
  target_include_directories(plm_experiment_gl PUBLIC
    $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}> $<INSTALL_INTERFACE:include>)
  target_include_directories(plm_experiment_gl PRIVATE ${STB_INCLUDE_DIR})
  # On-screen text: cairo rasterises DejaVu Sans, found by fontconfig (as the figures do).
  target_include_directories(plm_experiment_gl PRIVATE ${PLM_CAIRO_INCLUDE_DIRS})
  target_link_libraries(plm_experiment_gl
    PUBLIC plm_experiment PkgConfig::GLFW3 PkgConfig::EPOXY PkgConfig::X11 Threads::Threads
    PRIVATE plm_version ${PLM_CAIRO_LIBRARIES})
  # Not in unity builds: Xlib's `#define Status int` from one file would
  # rename plm::Status in the next.
  set_target_properties(plm_experiment_gl PROPERTIES UNITY_BUILD OFF)
endif()

add_executable(plm-experiment main.cpp)
target_link_libraries(plm-experiment PRIVATE plm_experiment plm_version CLI11::CLI11)
if(TARGET plm_experiment_gl)
  target_link_libraries(plm-experiment PRIVATE plm_experiment_gl)
  target_compile_definitions(plm-experiment PRIVATE PLM_HAVE_GL=1)
endif()
