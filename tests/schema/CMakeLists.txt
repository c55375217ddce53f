plm_add_test(schema_test SOURCES session_db_test.cpp tidy_trials_test.cpp LIBS plm_schema)
# PostgreSQL storage against a throw-away cluster (skips without the server binaries).
plm_add_test(schema_pg_test SOURCES pg_session_db_test.cpp LIBS plm_schema plm_test_pg)

# Committed attempts per second into SQLite and PostgreSQL (scripts/bench).
if(PLM_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(storage_bench storage_bench.cpp)
  target_link_libraries(storage_bench PRIVATE plm_schema plm_test_pg benchmark::benchmark)
endif()
