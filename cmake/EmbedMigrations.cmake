# kickoff_embed_migrations(OUT_CC SQL_FILES...): generates OUT_CC at build time
# holding every migration as a string, so the binaries carry their schema and
# never read db/migrations/ at run time. Regenerated when any .sql changes.

set(_kickoff_embed_script "${CMAKE_CURRENT_LIST_DIR}/embed_migrations_script.cmake")

function(kickoff_embed_migrations out_cc)
  string(JOIN "|" files ${ARGN})
  add_custom_command(
    OUTPUT "${out_cc}"
    COMMAND ${CMAKE_COMMAND} "-DOUT=${out_cc}" "-DFILES=${files}" -P "${_kickoff_embed_script}"
    DEPENDS ${ARGN} "${_kickoff_embed_script}"
    COMMENT "Embedding database migrations"
    VERBATIM)
endfunction()
