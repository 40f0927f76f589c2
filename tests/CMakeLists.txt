include(GoogleTest)

add_library(kickoff_test_support STATIC
  support/browser.cc
  support/fake_coordinator.cc
  support/fake_launcher.cc
  support/minisim_run.cc
  support/netns.cc
  support/rcg_builder.cc
  support/rcg_scan.cc
  support/stored_match.cc
  support/subprocess.cc
  support/tcp_proxy.cc
  support/temp_dir.cc
)
target_include_directories(kickoff_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(kickoff_test_support PUBLIC
  KICKOFF_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  KICKOFF_BINARY_DIR="${PROJECT_BINARY_DIR}")
target_link_libraries(kickoff_test_support PUBLIC kickoff_worker GTest::gtest GTest::gmock)
kickoff_set_defaults(kickoff_test_support)

# A team that writes garbage and fails in several ways (tests/support/noisy_team.cc).
add_executable(noisy-team support/noisy_team.cc)
kickoff_set_defaults(noisy-team)

# Unit tests mirror the tree: tests/unit/<folder>/<file>_test.cc.
add_executable(kickoff_unit_tests
  unit/analysis/null_test_test.cc
  unit/analysis/pass_detector_test.cc
  unit/analysis/pass_features_test.cc
  unit/analysis/possession_detector_test.cc
  unit/analysis/rcg_reader_test.cc
  unit/analysis/rcl_reader_test.cc
  unit/analysis/sprt_test.cc
  unit/analysis/sprt_bounds_test.cc
  unit/analysis/stats_test.cc
  unit/cli/extract_command_test.cc
  unit/cli/hostile_strings_test.cc
  unit/cli/train_command_test.cc
  unit/cli/validate_command_test.cc
  unit/client/api_client_test.cc
  unit/client/routes_test.cc
  unit/core/artifact_root_test.cc
  unit/core/failpoint_test.cc
  unit/core/batch_spec_test.cc
  unit/core/match_spec_test.cc
  unit/core/messages_test.cc
  unit/core/names_test.cc
  unit/core/printable_test.cc
  unit/core/rooted_fs_test.cc
  unit/core/sequential_spec_test.cc
  unit/core/server_spec_test.cc
  unit/core/status_test.cc
  unit/core/task_payloads_test.cc
  unit/core/strict_json_test.cc
  unit/core/team_spec_test.cc
  unit/core/utf8_test.cc
  unit/db/migrator_test.cc
  unit/db/store_test.cc
  unit/integrations/librcsc_features_test.cc
  unit/integrations/marking_test.cc
  unit/integrations/receiver_test.cc
  unit/orchestrator/api_routes_test.cc
  unit/orchestrator/artifact_staging_test.cc
  unit/orchestrator/coordinator_follow_ups_test.cc
  unit/orchestrator/coordinator_sequential_test.cc
  unit/orchestrator/coordinator_test.cc
  unit/orchestrator/follow_ups_test.cc
  unit/orchestrator/hot_path_plan_test.cc
  unit/orchestrator/http_server_reader_test.cc
  unit/orchestrator/sequential_test.cc
  unit/orchestrator/shared_root_test.cc
  unit/orchestrator/ui_routes_test.cc
  unit/reports/null_report_test.cc
  unit/reports/report_command_test.cc
  unit/reports/report_table_test.cc
  unit/reports/results_format_test.cc
  unit/sim/options_test.cc
  unit/sim/world_test.cc
  unit/trainer/dataset_test.cc
  unit/trainer/mlp_test.cc
  unit/worker/delivery_test.cc
  unit/worker/log_stream_test.cc
  unit/worker/match_outcome_test.cc
  unit/worker/match_runner_test.cc
  unit/worker/worker_loop_test.cc
  unit/source_rules_test.cc
)
target_link_libraries(kickoff_unit_tests PRIVATE
  kickoff_cli kickoff_orchestrator kickoff_reports kickoff_worker kickoff_db kickoff_trainer kickoff_analysis kickoff_core minisim_server_lib kickoff_test_support GTest::gtest_main
  SQLite::SQLite3 ZLIB::ZLIB)
kickoff_set_defaults(kickoff_unit_tests)
# The librcsc kit's headers as a team compiles them: C++17.
add_library(kickoff_kit_cxx17_check OBJECT unit/integrations/cxx17_check.cc)
set_target_properties(kickoff_kit_cxx17_check PROPERTIES CXX_STANDARD 17 CXX_EXTENSIONS OFF)
target_include_directories(kickoff_kit_cxx17_check PRIVATE ${PROJECT_SOURCE_DIR})
kickoff_set_defaults(kickoff_kit_cxx17_check)
add_dependencies(kickoff_unit_tests kickoff_kit_cxx17_check)
gtest_discover_tests(kickoff_unit_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)

# Tests that run the real programs (minisim, minisim-team, later kickoffd and
# workers) as processes on loopback.
add_executable(kickoff_integration_tests
  integration/extract_test.cc
  integration/hostile_input_test.cc
  integration/hostile_http_test.cc
  integration/hostile_shared_root_test.cc
  integration/kickoffd_test.cc
  integration/worker_heartbeat_test.cc
  integration/local_data_test.cc
  integration/report_test.cc
  integration/security_test.cc
  integration/shared_root_e2e_test.cc
  integration/null_test_e2e_test.cc
  integration/sequential_e2e_test.cc
  integration/match_runner_test.cc
  integration/minisim_faults_test.cc
  integration/process_test.cc
  integration/model_marking_test.cc
  integration/nightly_test.cc
  integration/minisim_test.cc
  integration/local_match_test.cc
  integration/pipeline_e2e_test.cc
  integration/worker_e2e_test.cc
)
target_link_libraries(kickoff_integration_tests PRIVATE kickoff_cli kickoff_client kickoff_worker kickoff_trainer kickoff_analysis kickoff_core minisim_team_lib minisim_local kickoff_test_support
  GTest::gtest_main SQLite::SQLite3 ZLIB::ZLIB)
kickoff_set_defaults(kickoff_integration_tests)
add_dependencies(kickoff_integration_tests minisim minisim-team noisy-team kickoffd kickoff-worker kickoff)
# The whole study on minisim (WorkerE2eTest.RetrainingOnAMinisimDatasetBeatsTheBaselines:
# 48 full matches and two trainings) takes about 160 s alone on 2 cores and has passed
# 300 s beside the cluster and real-stack tests: 600 s catches a hang all the same.
gtest_discover_tests(kickoff_integration_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# The fault suite (tests/fault/): daemons and workers killed, full disks,
# broken uploads, a crowd of clients. Real processes on loopback.
add_executable(kickoff_fault_tests
  fault/fault_test.cc
)
target_link_libraries(kickoff_fault_tests PRIVATE kickoff_cli kickoff_client kickoff_core kickoff_test_support
  GTest::gtest_main)
kickoff_set_defaults(kickoff_fault_tests)
add_dependencies(kickoff_fault_tests minisim minisim-team kickoffd kickoff-worker)
gtest_discover_tests(kickoff_fault_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS fault)

# The crash matrix (fault/crash_matrix_test.cc): one test per failpoint and
# artifact mode, each a small real batch with a crash in it.
add_executable(kickoff_crash_tests fault/crash_matrix_test.cc)
target_link_libraries(kickoff_crash_tests PRIVATE kickoff_cli kickoff_client kickoff_db kickoff_core
                      kickoff_test_support GTest::gtest_main)
kickoff_set_defaults(kickoff_crash_tests)
add_dependencies(kickoff_crash_tests minisim minisim-team kickoffd kickoff-worker)
gtest_discover_tests(kickoff_crash_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS crash)

# Beyond one machine (tests/cluster/): workers started by Slurm on a one-node
# cluster on loopback, and a worker on another host in a network namespace.
# Each skips, saying why, where its tools cannot run (they need root).
add_executable(kickoff_cluster_tests
  cluster/slurm_test.cc
  cluster/two_hosts_test.cc
)
target_link_libraries(kickoff_cluster_tests PRIVATE kickoff_cli kickoff_client kickoff_core kickoff_test_support
  GTest::gtest_main)
kickoff_set_defaults(kickoff_cluster_tests)
add_dependencies(kickoff_cluster_tests minisim minisim-team kickoffd kickoff-worker)
gtest_discover_tests(kickoff_cluster_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 400 LABELS cluster)

# The real stack (tests/real/): rcssserver 19 and real teams from the prefix in
# KICKOFF_RCSS_PREFIX (.ci/run prepares it from ../shared/rcss); each test
# skips, saying why, when it is unset.
add_executable(kickoff_real_tests
  real/cyrus2dbase_kickoff_test.cc
  real/kit_world_model_test.cc
  real/real_stack_test.cc
  real/study_scripts_test.cc
)
target_link_libraries(kickoff_real_tests PRIVATE kickoff_cli kickoff_client kickoff_trainer kickoff_analysis kickoff_core
  kickoff_test_support GTest::gtest_main ZLIB::ZLIB)
kickoff_set_defaults(kickoff_real_tests)
add_dependencies(kickoff_real_tests kickoffd kickoff-worker kickoff)
gtest_discover_tests(kickoff_real_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900 LABELS real)

# The dashboard in a real browser (tests/browser/): headless Chromium driven
# through the DevTools protocol against kickoffd with finished minisim batches.
add_executable(kickoff_browser_tests
  browser/dashboard_batch_test.cc
  browser/dashboard_fixture.cc
  browser/dashboard_remote_test.cc
  browser/dashboard_replay_test.cc
  browser/dashboard_test.cc
)
target_link_libraries(kickoff_browser_tests PRIVATE kickoff_cli kickoff_worker kickoff_client kickoff_analysis kickoff_core
  kickoff_test_support GTest::gtest_main)
kickoff_set_defaults(kickoff_browser_tests)
add_dependencies(kickoff_browser_tests minisim minisim-team kickoffd kickoff-worker kickoff)
gtest_discover_tests(kickoff_browser_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS browser)

# Every code block of README.md and docs/*.md run, validated or checked
# (tests/docs/docs_blocks_test.sh): docs_blocks all but the real stack's,
# docs_blocks_real those (skipped, exit 77, without KICKOFF_RCSS_PREFIX).
set(kickoff_docs_test ${CMAKE_CURRENT_SOURCE_DIR}/docs/docs_blocks_test.sh
  --source ${PROJECT_SOURCE_DIR} --bin ${CMAKE_RUNTIME_OUTPUT_DIRECTORY})
add_test(NAME docs_blocks COMMAND bash ${kickoff_docs_test})
set_tests_properties(docs_blocks PROPERTIES LABELS docs TIMEOUT 900)
add_test(NAME docs_blocks_real COMMAND bash ${kickoff_docs_test} --real)
set_tests_properties(docs_blocks_real PROPERTIES LABELS "real;docs" TIMEOUT 900 SKIP_RETURN_CODE 77)
