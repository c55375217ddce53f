# plm-serve tests: the real executable on a free loopback port, driven over
# HTTP by simulated participants (the lab's observers), plus unit tests of
# the request checks. Label `serve`; every test makes its own temp folder.
if(NOT TARGET plm_serve)
  return()  # plm-serve is not built (serve/CMakeLists.txt says why)
endif()
file(GLOB PLM_SERVE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(serve_tests ${PLM_SERVE_TESTS} serve_harness.cpp)
target_link_libraries(serve_tests PRIVATE plm_test_common plm_serve)
target_include_directories(serve_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/experiment)
add_dependencies(serve_tests plm-serve)
if(TARGET plm-analyze)
  add_dependencies(serve_tests plm-analyze)  # the sessions are read back by plm-analyze
endif()
gtest_discover_tests(serve_tests DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS serve ENVIRONMENT "PLM_BIN_DIR=${CMAKE_BINARY_DIR}")

# The page in headless Chromium, clicked through over the DevTools protocol
# (tests/serve/browser_driver.py, Python's standard library only). Label
# `browser`: not run under the sanitizers; skips without chromium.
add_executable(serve_browser_tests browser_test/serve_browser_test.cpp serve_harness.cpp)
target_link_libraries(serve_browser_tests PRIVATE plm_test_common plm_serve)
target_include_directories(serve_browser_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/experiment ${CMAKE_CURRENT_SOURCE_DIR})
add_dependencies(serve_browser_tests plm-serve)
gtest_discover_tests(serve_browser_tests DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS browser ENVIRONMENT "PLM_BIN_DIR=${CMAKE_BINARY_DIR}")
