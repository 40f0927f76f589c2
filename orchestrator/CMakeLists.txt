find_package(Boost 1.81 REQUIRED CONFIG)

add_library(kickoff_orchestrator STATIC
  api_routes.cc
  artifact_staging.cc
  coordinator.cc
  coordinator_views.cc
  coordinator_sequential.cc
  coordinator_shared.cc
  artifact_verifier.cc
  shared_root.cc
  daemon.cc
  data_lock.cc
  follow_ups.cc
  sequential.cc
  http_server.cc
  token.cc
)
target_link_libraries(kickoff_orchestrator PUBLIC kickoff_db kickoff_analysis kickoff_core Boost::headers Threads::Threads
                      PRIVATE spdlog::spdlog)
kickoff_set_defaults(kickoff_orchestrator)

add_executable(kickoffd kickoffd_main.cc)
target_link_libraries(kickoffd PRIVATE kickoff_orchestrator CLI11::CLI11 spdlog::spdlog)
kickoff_set_defaults(kickoffd)
