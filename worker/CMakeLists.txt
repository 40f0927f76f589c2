add_library(kickoff_worker STATIC
  delivery.cc
  extract_task.cc
  group_reaper.cc
  growing_upload.cc
  host.cc
  log_stream.cc
  match_evidence.cc
  match_outcome.cc
  match_run.cc
  match_runner.cc
  match_task.cc
  port_allocator.cc
  posix_launcher.cc
  process.cc
  run_files.cc
  train_task.cc
  worker_host.cc
  worker_loop.cc
)
target_link_libraries(kickoff_worker PUBLIC kickoff_client kickoff_analysis kickoff_trainer kickoff_core
  PRIVATE ZLIB::ZLIB spdlog::spdlog Threads::Threads)
kickoff_set_defaults(kickoff_worker)

# The holder of each process tree a worker starts (worker/hold_main.cc); it
# must sit next to every program that launches one.
add_executable(kickoff-hold hold_main.cc)
kickoff_set_defaults(kickoff-hold)
add_dependencies(kickoff_worker kickoff-hold)

add_executable(kickoff-worker kickoff_worker_main.cc)
target_link_libraries(kickoff-worker PRIVATE kickoff_worker CLI11::CLI11 spdlog::spdlog)
kickoff_set_defaults(kickoff-worker)
