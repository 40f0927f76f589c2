# kickoff_embed(OUT_CC KIND FILES...): generates OUT_CC at build time holding
# every file as a string, so that the binaries carry them and never read them
# from the source tree at run time. Regenerated when any of the files changes.
#   KIND migrations: db/migrations/NNNN_name.sql, as kickoff::db::EmbeddedMigrations();
#   KIND ui: the dashboard's files (ui/*, and Chart.js from Debian's
#     libjs-chart.js), as kickoff::orchestrator::EmbeddedUiFiles(), each under
#     its base name.

set(_kickoff_embed_script "${CMAKE_CURRENT_LIST_DIR}/embed_script.cmake")

function(kickoff_embed out_cc kind)
  string(JOIN "|" files ${ARGN})
  add_custom_command(
    OUTPUT "${out_cc}"
    COMMAND ${CMAKE_COMMAND} "-DOUT=${out_cc}" "-DKIND=${kind}" "-DFILES=${files}"
            -P "${_kickoff_embed_script}"
    DEPENDS ${ARGN} "${_kickoff_embed_script}"
    COMMENT "Embedding ${kind} files"
    VERBATIM)
endfunction()
