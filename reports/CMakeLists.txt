# The reports: Table 2 and 3, compare, the sequential and null tests, a
# batch's results and views, and the reports of a batch's dashboard page,
# each read through client::CoordinatorApi and rendered by report_table.
# Used by kickoffd (orchestrator/report_source.h) and by the CLI.
add_library(kickoff_reports STATIC
  batch_reports.cc
  batch_views.cc
  null_report.cc
  report_command.cc
  report_table.cc
  sprt_report.cc
  table2_report.cc
)
target_link_libraries(kickoff_reports PUBLIC kickoff_client kickoff_analysis kickoff_core)
kickoff_set_defaults(kickoff_reports)
