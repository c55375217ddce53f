plm_add_test(schema_test SOURCES session_db_test.cpp tidy_trials_test.cpp LIBS plm_schema)
