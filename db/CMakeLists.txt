file(GLOB KICKOFF_MIGRATIONS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/migrations/*.sql")
set(KICKOFF_MIGRATIONS_CC "${CMAKE_CURRENT_BINARY_DIR}/embedded_migrations.cc")
kickoff_embed("${KICKOFF_MIGRATIONS_CC}" migrations ${KICKOFF_MIGRATIONS})

add_library(kickoff_db STATIC
  database.cc
  migrator.cc
  store.cc
  store_reads.cc
  "${KICKOFF_MIGRATIONS_CC}"
)
target_link_libraries(kickoff_db PUBLIC kickoff_core PRIVATE SQLite::SQLite3)
kickoff_set_defaults(kickoff_db)
