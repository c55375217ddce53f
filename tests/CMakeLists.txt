find_package(GTest REQUIRED)
include(GoogleTest)

# Where the shared real motion-capture files live; tests that need them skip
# with a message when the folder is absent.
set(PLM_MOCAP_DIR "${CMAKE_SOURCE_DIR}/../shared/data/mocap" CACHE PATH "shared mocap folder")

add_library(plm_test_common INTERFACE)
target_include_directories(plm_test_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/common)
target_link_libraries(plm_test_common INTERFACE GTest::gtest GTest::gtest_main)
# Test drivers compile at -O1 in Release: the code under test is the
# libraries' (-O3); -O1 compiles a test file about 30 % faster than -O3.
target_compile_options(plm_test_common INTERFACE $<$<CONFIG:Release>:-O1>)
# Reading figures back: Debian's Python (xml.etree, pandas) and poppler's pdftoppm.
find_program(PLM_PYTHON3 python3 HINTS /usr/bin)
find_program(PLM_PDFTOPPM pdftoppm)
target_compile_definitions(plm_test_common INTERFACE
  PLM_PYTHON3="${PLM_PYTHON3}" PLM_PDFTOPPM="${PLM_PDFTOPPM}"
  PLM_SVG_TEXT="${CMAKE_CURRENT_SOURCE_DIR}/plot/svg_text.py"
  PLM_MOCAP_DIR="${PLM_MOCAP_DIR}"
  PLM_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  PLM_BINARY_DIR="${CMAKE_BINARY_DIR}")

# Reading PNG screenshots and figures back (stb_image compiled once).
add_library(plm_test_png STATIC ${CMAKE_CURRENT_SOURCE_DIR}/common/png_image.cpp)
target_include_directories(plm_test_png PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/common PRIVATE ${STB_INCLUDE_DIR})

# A throw-away PostgreSQL cluster (initdb/pg_ctl from Debian's postgresql) for
# the storage tests, benchmarks and load tests; self-contained (no plm code).
add_library(plm_test_pg STATIC ${CMAKE_CURRENT_SOURCE_DIR}/common/pg_cluster.cpp)
target_include_directories(plm_test_pg PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/common)

# plm_add_test(name SOURCES... LIBS...)
function(plm_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE plm_test_common ${T_LIBS})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "PLM_BIN_DIR=${CMAKE_BINARY_DIR}")
endfunction()

set(PLM_TEST_DIRS stimuli plot schema metric analysis experiment tools e2e serve)
if(NOT PLM_BUILD_E2E_TESTS)
  list(REMOVE_ITEM PLM_TEST_DIRS e2e)
endif()
foreach(dir ${PLM_TEST_DIRS})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
