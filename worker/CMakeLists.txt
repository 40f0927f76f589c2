add_library(kickoff_worker STATIC
  group_reaper.cc
  match_runner.cc
  port_allocator.cc
  process.cc
)
target_link_libraries(kickoff_worker PUBLIC kickoff_analysis kickoff_core PRIVATE ZLIB::ZLIB Threads::Threads)
kickoff_set_defaults(kickoff_worker)
