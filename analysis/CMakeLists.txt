find_package(Boost 1.81 REQUIRED CONFIG)  # Boost.Math's distributions (header-only)
add_library(kickoff_analysis STATIC
  line_reader.cc
  comparison.cc
  dataset_writer.cc
  match_summary.cc
  pass_detector.cc
  possession_detector.cc
  rcg_reader.cc
  rcl_reader.cc
  null_test.cc
  sprt.cc
  stats.cc
)
target_link_libraries(kickoff_analysis PUBLIC kickoff_core PRIVATE Boost::headers ZLIB::ZLIB)
kickoff_set_defaults(kickoff_analysis)
