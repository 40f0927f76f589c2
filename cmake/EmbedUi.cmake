# kickoff_embed_ui(OUT_CC FILES...): generates OUT_CC at build time holding
# every dashboard file (ui/*, and Chart.js from Debian's libjs-chart.js) as a
# string, so that kickoffd serves /ui/ with nothing to install beside it and
# nothing fetched at run time. Regenerated when any of the files changes.

set(_kickoff_embed_ui_script "${CMAKE_CURRENT_LIST_DIR}/embed_ui_script.cmake")

function(kickoff_embed_ui out_cc)
  string(JOIN "|" files ${ARGN})
  add_custom_command(
    OUTPUT "${out_cc}"
    COMMAND ${CMAKE_COMMAND} "-DOUT=${out_cc}" "-DFILES=${files}" -P "${_kickoff_embed_ui_script}"
    DEPENDS ${ARGN} "${_kickoff_embed_ui_script}"
    COMMENT "Embedding the dashboard's files"
    VERBATIM)
endfunction()
