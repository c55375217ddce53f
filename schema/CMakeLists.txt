# plm_schema: the session records. SQLite files (session_db.cpp) and a
# PostgreSQL database (pg_*.cpp, libpq) behind one storage interface
# (session_storage.h). The migrations of each engine, migrations/*.sql and
# migrations/postgresql/*.sql, are embedded into the library at build time as
# raw strings.
function(plm_embed_migrations out array glob)
  file(GLOB sql CONFIGURE_DEPENDS ${glob})
  add_custom_command(
    OUTPUT ${out}
    COMMAND ${CMAKE_COMMAND} -DOUT=${out} "-DSQL_FILES=${sql}" -DARRAY=${array}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_migrations.cmake
    DEPENDS ${sql} ${CMAKE_CURRENT_SOURCE_DIR}/embed_migrations.cmake
    COMMENT "Embedding ${array}"
    VERBATIM)
endfunction()
set(PLM_MIGRATIONS_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/schema/migrations.inc.h)
set(PLM_PG_MIGRATIONS_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/schema/pg_migrations.inc.h)
plm_embed_migrations(${PLM_MIGRATIONS_HEADER} kMigrations ${CMAKE_CURRENT_SOURCE_DIR}/migrations/*.sql)
plm_embed_migrations(${PLM_PG_MIGRATIONS_HEADER} kPgMigrations ${CMAKE_CURRENT_SOURCE_DIR}/migrations/postgresql/*.sql)

# libpq from Debian (libpq-dev): plm-serve --db postgresql://... and plm-analyze read it.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBPQ REQUIRED IMPORTED_TARGET libpq)

# tidy_trials.cpp: the tidy trial CSV of session data, shared by plm-analyze
# export and plm-experiment's per-session CSV.
add_library(plm_schema session_db.cpp session_storage.cpp pg_connection.cpp pg_session_db.cpp tidy_trials.cpp
            ${PLM_MIGRATIONS_HEADER} ${PLM_PG_MIGRATIONS_HEADER})
target_include_directories(plm_schema PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}>)
target_include_directories(plm_schema PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(plm_schema PUBLIC SQLite::SQLite3 plm_stimuli PRIVATE nlohmann_json::nlohmann_json PkgConfig::LIBPQ)
