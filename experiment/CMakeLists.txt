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
  PUBLIC plm_stimuli plm_builtin_summary plm_schema nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE plm_version)
option(PLM_EXPERIMENT_WITH_METRIC "Observers may use fitted metric files (links plm_metric)" ON)
if(TARGET plm_metric AND PLM_EXPERIMENT_WITH_METRIC)
  target_link_libraries(plm_experiment PRIVATE plm_metric)
  target_compile_definitions(plm_experiment PRIVATE PLM_HAVE_METRIC=1)
endif()

include(GNUInstallDirs)
file(GLOB PLM_EXPERIMENT_GL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/gl/*.cpp)
if(PLM_BUILD_GUI AND PLM_EXPERIMENT_GL_SOURCES)
  # The window front end's objects, position-independent: they make the
  # module plm-experiment loads when a window is asked for
  # (experiment/window_module.h), and the static library the GL tests link.
  add_library(plm_experiment_gl_objects OBJECT ${PLM_EXPERIMENT_GL_SOURCES})
  set_target_properties(plm_experiment_gl_objects PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_include_directories(plm_experiment_gl_objects PUBLIC
    $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}> $<INSTALL_INTERFACE:include>)
  target_include_directories(plm_experiment_gl_objects PRIVATE ${STB_INCLUDE_DIR})
  # On-screen text: cairo rasterises DejaVu Sans, found by fontconfig (as the figures do).
  target_include_directories(plm_experiment_gl_objects PRIVATE ${PLM_CAIRO_INCLUDE_DIRS})
  target_link_libraries(plm_experiment_gl_objects
    PUBLIC plm_experiment PkgConfig::GLFW3 PkgConfig::EPOXY PkgConfig::X11 Threads::Threads
    PRIVATE plm_version)
  # Not in unity builds: Xlib's `#define Status int` from one file would
  # rename plm::Status in the next.
  set_target_properties(plm_experiment_gl_objects PROPERTIES UNITY_BUILD OFF)

  add_library(plm_experiment_gl STATIC $<TARGET_OBJECTS:plm_experiment_gl_objects>)
  target_link_libraries(plm_experiment_gl
    PUBLIC plm_experiment PkgConfig::GLFW3 PkgConfig::EPOXY PkgConfig::X11 Threads::Threads
    PRIVATE plm_version ${PLM_CAIRO_LIBRARIES})
  target_include_directories(plm_experiment_gl PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}>)

  # The module links the GL, X11 and cairo libraries only; the plm code it
  # calls resolves against plm-experiment's own (ENABLE_EXPORTS below).
  add_library(plm_experiment_window MODULE $<TARGET_OBJECTS:plm_experiment_gl_objects>)
  set_target_properties(plm_experiment_window PROPERTIES PREFIX "" OUTPUT_NAME plm-experiment-window)
  target_link_libraries(plm_experiment_window PRIVATE
    PkgConfig::GLFW3 PkgConfig::EPOXY PkgConfig::X11 Threads::Threads ${PLM_CAIRO_LIBRARIES})
  install(TARGETS plm_experiment_window LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/plm)
endif()

add_executable(plm-experiment main.cpp)
target_link_libraries(plm-experiment PRIVATE plm_experiment plm_version CLI11::CLI11)
if(TARGET plm_experiment_window)
  add_dependencies(plm-experiment plm_experiment_window)
  # Every plm symbol the module may call is in the tool and exported: the
  # libraries whole, their symbols in the dynamic table.
  set_target_properties(plm-experiment PROPERTIES ENABLE_EXPORTS ON)
  target_link_options(plm-experiment PRIVATE "LINKER:--whole-archive" $<TARGET_FILE:plm_experiment>
    $<TARGET_FILE:plm_stimuli> $<TARGET_FILE:plm_core> "LINKER:--no-whole-archive")
  target_compile_definitions(plm-experiment PRIVATE PLM_HAVE_GL=1
    PLM_WINDOW_MODULE_INSTALLED="../${CMAKE_INSTALL_LIBDIR}/plm/plm-experiment-window.so")
endif()
