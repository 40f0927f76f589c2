# The CLI's commands live in a library so tests can run them in-process.
add_library(kickoff_cli STATIC
  api_commands.cc
  batch_reports.cc
  batch_views.cc
  extract_command.cc
  local_data.cc
  null_report.cc
  preflight.cc
  report_command.cc
  sprt_report.cc
  report_table.cc
  table2_report.cc
  run_command.cc
  train_command.cc
  validate_command.cc
)
target_link_libraries(kickoff_cli PUBLIC kickoff_client kickoff_core PRIVATE kickoff_analysis kickoff_trainer kickoff_orchestrator kickoff_worker)
kickoff_set_defaults(kickoff_cli)

add_executable(kickoff main.cc)
target_link_libraries(kickoff PRIVATE kickoff_cli CLI11::CLI11)
kickoff_set_defaults(kickoff)
