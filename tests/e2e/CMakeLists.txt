# End-to-end tests: the real executables on real files.
set(PLM_E2E_LIBS plm_stimuli)
if(TARGET plm_metric)
  list(APPEND PLM_E2E_LIBS plm_metric)
endif()

add_executable(e2e_tests pipeline_test.cpp recovery_test.cpp real_walks_test.cpp)
target_link_libraries(e2e_tests PRIVATE plm_test_common ${PLM_E2E_LIBS})
gtest_discover_tests(e2e_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS e2e TIMEOUT 600)

add_executable(e2e_gui_tests gui_smoke_test.cpp)
target_link_libraries(e2e_gui_tests PRIVATE plm_test_common plm_schema)
# One label, not the list "e2e;gui": gtest_discover_tests writes PROPERTIES
# unquoted, so a list splits into stray key/value pairs and the resource lock
# is lost (these windows then ran beside the other GUI tests on one display).
# "e2e_gui" still matches both `ctest -L gui` and `-L e2e` (labels are regexes).
# RUN_SERIAL: a windowed replay clicks on the real clock within 20 ms of the
# recording (kWindowReplayToleranceS); beside a CPU-heavy test on a 2-core
# machine its input thread once woke later than that.
gtest_discover_tests(e2e_gui_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS e2e_gui RESOURCE_LOCK x_display TIMEOUT 300
  RUN_SERIAL TRUE)

# The executables must be built before these tests run.
foreach(tool plm-stimuli plm-experiment plm-analyze plm-fit)
  if(TARGET ${tool})
    add_dependencies(e2e_tests ${tool})
    add_dependencies(e2e_gui_tests ${tool})
  endif()
endforeach()

add_test(NAME e2e.install_example
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_example_test.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
set_tests_properties(e2e.install_example PROPERTIES LABELS e2e TIMEOUT 300)
