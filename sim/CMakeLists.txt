# minisim and minisim-team: a stand-in for rcssserver and real teams. Outside
# programs: of kickoff they use only core's header-only S-expression cursor.
add_library(minisim_common STATIC
  common/playmode.cc
)
target_include_directories(minisim_common PUBLIC ${PROJECT_SOURCE_DIR})
kickoff_set_defaults(minisim_common)


add_library(minisim_server_lib STATIC
  server/log_writer.cc
  server/options.cc
  server/protocol.cc
  server/server.cc
  server/world.cc
)
target_link_libraries(minisim_server_lib PUBLIC minisim_common PRIVATE ZLIB::ZLIB)
kickoff_set_defaults(minisim_server_lib)

add_executable(minisim server/main.cc)
target_link_libraries(minisim PRIVATE minisim_server_lib)
kickoff_set_defaults(minisim)

add_library(minisim_team_lib STATIC
  team/brain.cc
  team/world_view.cc
)
target_link_libraries(minisim_team_lib PUBLIC minisim_common)
kickoff_set_defaults(minisim_team_lib)

add_executable(minisim-team team/main.cc)
target_link_libraries(minisim-team PRIVATE minisim_team_lib)
kickoff_set_defaults(minisim-team)

# A whole match in one process (World and two TeamBrains), for studies that
# need many matches (bench/null_bench.cc).
add_library(minisim_local STATIC
  local/local_match.cc
)
target_link_libraries(minisim_local PUBLIC minisim_server_lib minisim_team_lib)
kickoff_set_defaults(minisim_local)
