file(GLOB PLM_STIMULI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
plm_add_test(stimuli_tests SOURCES ${PLM_STIMULI_TESTS} LIBS plm_stimuli plm_builtin_summary)

if(PLM_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  # Gait-loop construction on the shared real walks (skips when the folder is absent).
  add_executable(gait_bench gait_bench.cpp)
  target_link_libraries(gait_bench PRIVATE plm_stimuli benchmark::benchmark)
  target_compile_definitions(gait_bench PRIVATE PLM_MOCAP_DIR="${PLM_MOCAP_DIR}")
  # Baking default21 and the shared-walks manifest (targets: < 1 s and < 5 s).
  add_executable(bake_bench bake_bench.cpp)
  target_link_libraries(bake_bench PRIVATE plm_stimuli benchmark::benchmark)
  target_compile_definitions(bake_bench PRIVATE PLM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  # BVH parsing MB/s and retargeting frames/s on the shared real files.
  add_executable(bvh_bench bvh_bench.cpp)
  target_link_libraries(bvh_bench PRIVATE plm_stimuli benchmark::benchmark)
  target_compile_definitions(bvh_bench PRIVATE PLM_MOCAP_DIR="${PLM_MOCAP_DIR}")
endif()
