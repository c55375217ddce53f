# plm_schema: the session database (SQLite). The migrations in migrations/*.sql
# are embedded into the library at build time as raw strings.
file(GLOB PLM_MIGRATIONS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/migrations/*.sql)
set(PLM_MIGRATIONS_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/schema/migrations.inc.h)
add_custom_command(
  OUTPUT ${PLM_MIGRATIONS_HEADER}
  COMMAND ${CMAKE_COMMAND} -DOUT=${PLM_MIGRATIONS_HEADER} "-DSQL_FILES=${PLM_MIGRATIONS}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_migrations.cmake
  DEPENDS ${PLM_MIGRATIONS} ${CMAKE_CURRENT_SOURCE_DIR}/embed_migrations.cmake
  COMMENT "Embedding session database migrations"
  VERBATIM)

# tidy_trials.cpp: the tidy trial CSV of session data, shared by plm-analyze
# export and plm-experiment's per-session CSV.
add_library(plm_schema session_db.cpp tidy_trials.cpp ${PLM_MIGRATIONS_HEADER})
target_include_directories(plm_schema PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}>)
target_include_directories(plm_schema PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(plm_schema PUBLIC SQLite::SQLite3 plm_stimuli PRIVATE nlohmann_json::nlohmann_json)
