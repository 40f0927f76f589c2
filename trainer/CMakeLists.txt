add_library(kickoff_trainer STATIC
  dataset.cc
  mlp.cc
  train_job.cc
)
target_link_libraries(kickoff_trainer PUBLIC kickoff_analysis kickoff_core Eigen3::Eigen)
kickoff_set_defaults(kickoff_trainer)
