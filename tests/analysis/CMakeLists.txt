# Analysis tests: maths on planted truths, databases built through the schema
# layer, the real plm-analyze executable, and the report in headless Chromium.
set(PLM_ANALYSIS_TEST_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/maths_test.cpp ${CMAKE_CURRENT_SOURCE_DIR}/triangle_null_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/sim_study.cpp)
foreach(f study_test.cpp cli_test.cpp figures_test.cpp balance_test.cpp)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${f})
    list(APPEND PLM_ANALYSIS_TEST_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/${f})
  endif()
endforeach()
plm_add_test(analysis_tests SOURCES ${PLM_ANALYSIS_TEST_SOURCES} LIBS plm_analysis)
if(TARGET plm-analyze)
  add_dependencies(analysis_tests plm-analyze)
endif()

# The report rendered by a real browser; label "browser" (skips without chromium).
if(PLM_BUILD_E2E_TESTS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/report_browser_test.cpp)
  add_executable(analysis_browser_tests ${CMAKE_CURRENT_SOURCE_DIR}/report_browser_test.cpp
                 ${CMAKE_CURRENT_SOURCE_DIR}/sim_study.cpp)
  target_link_libraries(analysis_browser_tests PRIVATE plm_test_common plm_test_png plm_analysis)
  add_dependencies(analysis_browser_tests plm-analyze)
  gtest_discover_tests(analysis_browser_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS browser)
endif()

if(PLM_BUILD_BENCHMARKS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/analysis_bench.cpp)
  find_package(benchmark REQUIRED)
  add_executable(analysis_bench ${CMAKE_CURRENT_SOURCE_DIR}/analysis_bench.cpp ${CMAKE_CURRENT_SOURCE_DIR}/sim_study.cpp)
  target_link_libraries(analysis_bench PRIVATE plm_analysis benchmark::benchmark)
  target_include_directories(analysis_bench PRIVATE ${CMAKE_SOURCE_DIR}/tests)
endif()
