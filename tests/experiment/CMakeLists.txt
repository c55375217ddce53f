# Experiment tests. gl_*_test.cpp need a window (label gui) and go into their
# own executable, built only with the GL front end.
file(GLOB PLM_EXPERIMENT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
file(GLOB PLM_EXPERIMENT_GL_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/gl_*_test.cpp)
if(PLM_EXPERIMENT_GL_TESTS)
  list(REMOVE_ITEM PLM_EXPERIMENT_TESTS ${PLM_EXPERIMENT_GL_TESTS})
endif()

plm_add_test(experiment_test SOURCES ${PLM_EXPERIMENT_TESTS} LIBS plm_experiment)
if(TARGET plm_metric AND PLM_EXPERIMENT_WITH_METRIC)
  target_link_libraries(experiment_test PRIVATE plm_metric)
  target_compile_definitions(experiment_test PRIVATE PLM_HAVE_METRIC=1)
endif()
# The executable tests run plm-experiment: build it first.
if(TARGET plm-experiment)
  add_dependencies(experiment_test plm-experiment)
endif()
# The counterbalancing and per-session CSV tests read sessions back with plm-analyze.
if(TARGET plm-analyze)
  add_dependencies(experiment_test plm-analyze)
endif()

if(PLM_EXPERIMENT_GL_TESTS AND TARGET plm_experiment_gl)
  add_executable(experiment_gl_test ${PLM_EXPERIMENT_GL_TESTS})
  # Not in unity builds: the GL tests include Xlib, whose `#define Status int` would
  # rename plm::Status in the next file.
  set_target_properties(experiment_gl_test PROPERTIES UNITY_BUILD OFF)
  target_link_libraries(experiment_gl_test PRIVATE plm_test_common plm_test_png plm_experiment_gl)
  if(TARGET plm-experiment)
    add_dependencies(experiment_gl_test plm-experiment)
  endif()
  gtest_discover_tests(experiment_gl_test DISCOVERY_TIMEOUT 60
    # One X display is shared: synthetic clicks must not reach another test's window.
    PROPERTIES LABELS gui RESOURCE_LOCK x_display ENVIRONMENT "PLM_BIN_DIR=${CMAKE_BINARY_DIR}")
endif()

if(PLM_BUILD_BENCHMARKS)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_executable(experiment_bench experiment_bench.cpp)
    target_link_libraries(experiment_bench PRIVATE plm_experiment benchmark::benchmark)
    # BM_29Processes runs the real plm-experiment binary.
    target_compile_definitions(experiment_bench PRIVATE PLM_BINARY_DIR="${CMAKE_BINARY_DIR}" PLM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
    if(TARGET plm-experiment)
      add_dependencies(experiment_bench plm-experiment)
    endif()
  endif()
endif()
