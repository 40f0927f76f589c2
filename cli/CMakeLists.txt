# The CLI's commands live in a library so tests can run them in-process.
add_library(kickoff_cli STATIC
  api_commands.cc
  extract_command.cc
  local_data.cc
  preflight.cc
  run_command.cc
  train_command.cc
  validate_command.cc
)
target_link_libraries(kickoff_cli PUBLIC kickoff_reports kickoff_client kickoff_core PRIVATE kickoff_analysis kickoff_trainer kickoff_orchestrator kickoff_worker)
kickoff_set_defaults(kickoff_cli)

add_executable(kickoff main.cc)
target_link_libraries(kickoff PRIVATE kickoff_cli CLI11::CLI11)
kickoff_set_defaults(kickoff)
