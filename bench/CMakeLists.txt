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
