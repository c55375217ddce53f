# Tests of the executables: each *_test.cpp runs a real tool binary (found via
# PLM_BINARY_DIR) and checks exit codes, stderr and outputs. They link every
# tool library that exists so any tool's test can use the library to check results.
file(GLOB PLM_TOOLS_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
set(PLM_TOOLS_LIBS)
foreach(lib plm_stimuli plm_schema plm_metric plm_analysis plm_experiment)
  if(TARGET ${lib})
    list(APPEND PLM_TOOLS_LIBS ${lib})
  endif()
endforeach()
if(PLM_TOOLS_TESTS)
  plm_add_test(tools_tests SOURCES ${PLM_TOOLS_TESTS} LIBS ${PLM_TOOLS_LIBS})
  # The tests run the binaries, so build them first.
  foreach(tool plm-stimuli plm-experiment plm-analyze plm-fit)
    if(TARGET ${tool})
      add_dependencies(tools_tests ${tool})
    endif()
  endforeach()
endif()
