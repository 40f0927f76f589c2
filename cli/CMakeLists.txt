# The CLI's commands live in a library so tests can run them in-process.
add_library(kickoff_cli STATIC
  validate_command.cc
)
target_link_libraries(kickoff_cli PUBLIC kickoff_core)
kickoff_set_defaults(kickoff_cli)

add_executable(kickoff main.cc)
target_link_libraries(kickoff PRIVATE kickoff_cli CLI11::CLI11)
kickoff_set_defaults(kickoff)
