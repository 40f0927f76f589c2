find_package(Boost 1.81 REQUIRED CONFIG COMPONENTS url)  # Boost.URL is compiled

# The dashboard's files, compiled in: ui/* and Chart.js 3.9 from Debian's
# libjs-chart.js (scripts/install-deps.sh installs it).
find_file(KICKOFF_CHARTJS chart.min.js PATHS /usr/share/javascript/chart.js NO_DEFAULT_PATH)
if(NOT KICKOFF_CHARTJS)
  message(FATAL_ERROR "Chart.js not found in /usr/share/javascript/chart.js: "
                      "apt-get install libjs-chart.js (scripts/install-deps.sh does)")
endif()
file(GLOB KICKOFF_UI_FILES CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/ui/*")
set(KICKOFF_UI_CC "${CMAKE_CURRENT_BINARY_DIR}/embedded_ui.cc")
kickoff_embed("${KICKOFF_UI_CC}" ui ${KICKOFF_UI_FILES} "${KICKOFF_CHARTJS}")
# Chart.js is one string of 200 KB, past what -Wpedantic lets a literal be.
set_source_files_properties("${KICKOFF_UI_CC}" PROPERTIES COMPILE_OPTIONS "-Wno-overlength-strings")

add_library(kickoff_orchestrator STATIC
  api_routes.cc
  artifact_staging.cc
  coordinator.cc
  coordinator_views.cc
  coordinator_follow_ups.cc
  coordinator_sequential.cc
  coordinator_shared.cc
  artifact_verifier.cc
  shared_root.cc
  daemon.cc
  data_lock.cc
  follow_ups.cc
  report_source.cc
  sequential.cc
  http_answer.cc
  http_server.cc
  token.cc
  ui_access.cc
  ui_assets.cc
  ui_routes.cc
  ${KICKOFF_UI_CC}
)
target_link_libraries(kickoff_orchestrator PUBLIC kickoff_db kickoff_analysis kickoff_core Boost::headers Threads::Threads
                      PRIVATE kickoff_reports spdlog::spdlog Boost::url)
kickoff_set_defaults(kickoff_orchestrator)

add_executable(kickoffd kickoffd_main.cc)
target_link_libraries(kickoffd PRIVATE kickoff_orchestrator CLI11::CLI11 spdlog::spdlog)
kickoff_set_defaults(kickoffd)
