add_executable(store_bench store_bench.cc)
target_link_libraries(store_bench PRIVATE kickoff_db kickoff_core benchmark::benchmark)
kickoff_set_defaults(store_bench)

add_executable(minisim_bench minisim_bench.cc)
target_link_libraries(minisim_bench PRIVATE benchmark::benchmark)
target_include_directories(minisim_bench PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(minisim_bench minisim minisim-team)
kickoff_set_defaults(minisim_bench)

add_executable(api_bench api_bench.cc)
target_link_libraries(api_bench PRIVATE kickoff_orchestrator kickoff_client benchmark::benchmark)
target_compile_definitions(api_bench PRIVATE KICKOFF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
kickoff_set_defaults(api_bench)

add_executable(worker_bench worker_bench.cc)
target_link_libraries(worker_bench PRIVATE kickoff_orchestrator kickoff_worker kickoff_client benchmark::benchmark)
target_compile_definitions(worker_bench PRIVATE KICKOFF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(worker_bench minisim minisim-team)
kickoff_set_defaults(worker_bench)

add_executable(extract_bench extract_bench.cc)
target_link_libraries(extract_bench PRIVATE kickoff_analysis benchmark::benchmark)
target_include_directories(extract_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(extract_bench PRIVATE KICKOFF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(extract_bench minisim minisim-team)
kickoff_set_defaults(extract_bench)

add_executable(trainer_bench trainer_bench.cc)
target_link_libraries(trainer_bench PRIVATE kickoff_trainer kickoff_analysis benchmark::benchmark)
target_include_directories(trainer_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(trainer_bench PRIVATE KICKOFF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
kickoff_set_defaults(trainer_bench)

add_executable(real_bench real_bench.cc)
target_link_libraries(real_bench PRIVATE kickoff_orchestrator kickoff_worker kickoff_client kickoff_trainer benchmark::benchmark)
target_compile_definitions(real_bench PRIVATE KICKOFF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
kickoff_set_defaults(real_bench)

add_executable(sprt_bench sprt_bench.cc)
target_link_libraries(sprt_bench PRIVATE kickoff_analysis benchmark::benchmark)
target_include_directories(sprt_bench PRIVATE ${PROJECT_SOURCE_DIR})
kickoff_set_defaults(sprt_bench)

add_executable(fleet_bench fleet_bench.cc)
target_link_libraries(fleet_bench PRIVATE kickoff_client kickoff_core)
target_include_directories(fleet_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(fleet_bench PRIVATE KICKOFF_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  KICKOFF_KICKOFFD="$<TARGET_FILE:kickoffd>")
add_dependencies(fleet_bench kickoffd)
kickoff_set_defaults(fleet_bench)

# The dashboard in headless Chromium, with the browser helper of the tests.
add_executable(ui_bench ui_bench.cc
  ${PROJECT_SOURCE_DIR}/tests/support/browser.cc
  ${PROJECT_SOURCE_DIR}/tests/support/stored_match.cc
  ${PROJECT_SOURCE_DIR}/tests/support/subprocess.cc
  ${PROJECT_SOURCE_DIR}/tests/support/temp_dir.cc)
target_link_libraries(ui_bench PRIVATE kickoff_orchestrator kickoff_client kickoff_analysis kickoff_core)
target_include_directories(ui_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(ui_bench PRIVATE KICKOFF_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  KICKOFF_BINARY_DIR="${PROJECT_BINARY_DIR}" KICKOFF_KICKOFFD="$<TARGET_FILE:kickoffd>")
add_dependencies(ui_bench kickoffd)
kickoff_set_defaults(ui_bench)

add_executable(shared_root_bench shared_root_bench.cc)
target_link_libraries(shared_root_bench PRIVATE kickoff_client kickoff_core)
target_include_directories(shared_root_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(shared_root_bench PRIVATE KICKOFF_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  KICKOFF_KICKOFFD="$<TARGET_FILE:kickoffd>")
add_dependencies(shared_root_bench kickoffd)
kickoff_set_defaults(shared_root_bench)

# The null study: A/A batches on minisim played in process (sim/local), their
# bias and dispersion, and the shipped sequential example's false-H1 rate.
add_executable(null_bench null_bench.cc)
target_link_libraries(null_bench PRIVATE kickoff_orchestrator minisim_local benchmark::benchmark)
target_include_directories(null_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(null_bench PRIVATE KICKOFF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
kickoff_set_defaults(null_bench)

# The librcsc kit's cost per call (integrations/librcsc/).
add_executable(kit_bench kit_bench.cc)
target_link_libraries(kit_bench PRIVATE kickoff_trainer kickoff_analysis)
target_include_directories(kit_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(kit_bench PRIVATE KICKOFF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
kickoff_set_defaults(kit_bench)

# kickoffd's memory under 1,000 unauthenticated connections announcing 1 MiB bodies.
add_executable(http_bench http_bench.cc)
target_link_libraries(http_bench PRIVATE benchmark::benchmark)
target_include_directories(http_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(http_bench PRIVATE KICKOFF_KICKOFFD="$<TARGET_FILE:kickoffd>")
add_dependencies(http_bench kickoffd)
kickoff_set_defaults(http_bench)
