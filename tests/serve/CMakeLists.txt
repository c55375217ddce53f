# plm-serve tests: the real executable on a free loopback port, driven over
# HTTP by simulated participants (the lab's observers), plus unit tests of
# the request checks. Label `serve`; every test makes its own temp folder.
if(NOT TARGET plm_serve)
  return()  # plm-serve is not built (serve/CMakeLists.txt says why)
endif()
file(GLOB PLM_SERVE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
list(REMOVE_ITEM PLM_SERVE_TESTS ${CMAKE_CURRENT_SOURCE_DIR}/load_test.cpp ${CMAKE_CURRENT_SOURCE_DIR}/admin_page_test.cpp)
add_executable(serve_tests ${PLM_SERVE_TESTS} serve_harness.cpp)
# plm_test_pg: the throw-away PostgreSQL cluster of pg_serve_test.cpp.
target_link_libraries(serve_tests PRIVATE plm_test_common plm_serve plm_test_pg)
target_include_directories(serve_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/experiment)
add_dependencies(serve_tests plm-serve)
if(TARGET plm-analyze)
  add_dependencies(serve_tests plm-analyze)  # the sessions are read back by plm-analyze
endif()
if(TARGET plm-experiment)
  add_dependencies(serve_tests plm-experiment)  # online sessions replayed in the lab runner
endif()
gtest_discover_tests(serve_tests DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS serve ENVIRONMENT "PLM_BIN_DIR=${CMAKE_BINARY_DIR}")

if(PLM_BUILD_E2E_TESTS)
# The page in headless Chromium, clicked through over the DevTools protocol
# (tests/serve/browser_driver.py, Python's standard library only), and its
# mannequin compared with the lab renderer's (plm-experiment under Xvfb).
# Label `browser`: not run under the sanitizers; skips without chromium.
add_executable(serve_browser_tests browser_test/serve_browser_test.cpp serve_harness.cpp)
target_link_libraries(serve_browser_tests PRIVATE plm_test_common plm_test_png plm_serve)
target_include_directories(serve_browser_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/experiment ${CMAKE_CURRENT_SOURCE_DIR})
add_dependencies(serve_browser_tests plm-serve plm-experiment)
# RESOURCE_LOCK cpu_bound_servers: never beside the 200-participant load
# tests, which keep both cores busy. Beside them the starved page once left a
# trial's clicks unrecorded until the trial timed out (64 attempts, not 63).
gtest_discover_tests(serve_browser_tests DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS browser RESOURCE_LOCK cpu_bound_servers ENVIRONMENT "PLM_BIN_DIR=${CMAKE_BINARY_DIR}")

# The admin page in headless Chromium (admin_page_driver.py). Label `browser`.
add_executable(serve_admin_page_tests admin_page_test.cpp serve_harness.cpp)
target_link_libraries(serve_admin_page_tests PRIVATE plm_test_common plm_serve)
target_include_directories(serve_admin_page_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/experiment)
add_dependencies(serve_admin_page_tests plm-serve)
gtest_discover_tests(serve_admin_page_tests DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS browser ENVIRONMENT "PLM_BIN_DIR=${CMAKE_BINARY_DIR}")

# 200 participants with a SIGKILL mid-run (load_test.cpp). Label `load`: its
# own executable, so the sanitizer pass can leave it out (ctest -LE load).
add_executable(serve_load_tests load_test.cpp serve_harness.cpp)
target_link_libraries(serve_load_tests PRIVATE plm_test_common plm_serve plm_test_pg)
target_include_directories(serve_load_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/experiment)
add_dependencies(serve_load_tests plm-serve)
gtest_discover_tests(serve_load_tests DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS serve_load TIMEOUT 600 RESOURCE_LOCK cpu_bound_servers ENVIRONMENT "PLM_BIN_DIR=${CMAKE_BINARY_DIR}")
endif()

# Figures (scripts/bench): attempts per second into SQLite, and participants
# held at p99 request latency <= 50 ms, against the real plm-serve.
if(PLM_BUILD_BENCHMARKS)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_executable(serve_bench serve_bench.cpp serve_harness.cpp)
    target_link_libraries(serve_bench PRIVATE plm_serve benchmark::benchmark)
    target_include_directories(serve_bench PRIVATE ${CMAKE_SOURCE_DIR}/tests/experiment ${CMAKE_SOURCE_DIR}/tests/common)
    target_compile_definitions(serve_bench PRIVATE PLM_BINARY_DIR="${CMAKE_BINARY_DIR}" PLM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
    add_dependencies(serve_bench plm-serve)
  endif()
endif()
