add_library(kickoff_core STATIC
  artifact_root.cc
  batch_spec.cc
  durable.cc
  enums.cc
  failpoint.cc
  match_spec.cc
  messages.cc
  messages_views.cc
  messages_sequential.cc
  task_payloads.cc
  names.cc
  placeholders.cc
  printable.cc
  secret.cc
  sequential_spec.cc
  server_spec.cc
  rooted_fs.cc
  sha256.cc
  status.cc
  strict_json.cc
  team_spec.cc
  token_file.cc
  utf8.cc
)
target_include_directories(kickoff_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(kickoff_core PUBLIC nlohmann_json::nlohmann_json PRIVATE OpenSSL::Crypto)
kickoff_set_defaults(kickoff_core)
if(KICKOFF_FAILPOINTS)
  set_source_files_properties(failpoint.cc PROPERTIES COMPILE_DEFINITIONS KICKOFF_FAILPOINTS=1)
endif()
