add_executable(store_bench store_bench.cc)
target_link_libraries(store_bench PRIVATE kickoff_db kickoff_core benchmark::benchmark)
kickoff_set_defaults(store_bench)
