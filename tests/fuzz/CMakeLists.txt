# libFuzzer targets (clang only): configured by scripts/fuzz.sh with
# -DKICKOFF_FUZZ=ON and KICKOFF_SANITIZE=address,undefined,fuzzer-no-link, so
# that the libraries they link are instrumented too.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "KICKOFF_FUZZ needs clang++ (scripts/fuzz.sh configures it)")
endif()

# clang 14 cannot emit UBSan checks in the coroutines of the HTTP server
# ("Cannot represent a difference across sections"): AddressSanitizer only there.
# (a source property: it comes after the target's sanitizer flags).
set_source_files_properties(${PROJECT_SOURCE_DIR}/orchestrator/http_server.cc
  DIRECTORY ${PROJECT_SOURCE_DIR}/orchestrator PROPERTIES COMPILE_OPTIONS -fno-sanitize=undefined)

set(KICKOFF_FUZZ_TARGETS rcg_reader rcl_reader config http_request api_json worker_messages
  sequential)
set(fuzz_libs_rcg_reader kickoff_analysis kickoff_core)
set(fuzz_libs_rcl_reader kickoff_analysis kickoff_core)
set(fuzz_libs_config kickoff_core)
set(fuzz_libs_http_request kickoff_orchestrator kickoff_core)
set(fuzz_libs_api_json kickoff_orchestrator kickoff_core)
set(fuzz_libs_worker_messages kickoff_worker kickoff_core)
set(fuzz_libs_sequential kickoff_analysis kickoff_core)
foreach(t IN LISTS KICKOFF_FUZZ_TARGETS)
  add_executable(fuzz_${t} ${t}_fuzz.cc)
  target_include_directories(fuzz_${t} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(fuzz_${t} PRIVATE ${fuzz_libs_${t}})
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  kickoff_set_defaults(fuzz_${t})
endforeach()
add_custom_target(fuzz_targets DEPENDS fuzz_rcg_reader fuzz_rcl_reader fuzz_config fuzz_http_request
  fuzz_api_json fuzz_worker_messages fuzz_sequential)
