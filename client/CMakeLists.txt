# The API client shared by the CLI, the worker and the tests.
find_package(Boost 1.81 REQUIRED CONFIG COMPONENTS url)  # Boost.URL is compiled
add_library(kickoff_client STATIC
  api_client.cc
  coordinator_api.cc
  routes.cc
)
target_link_libraries(kickoff_client PUBLIC kickoff_core Boost::headers Threads::Threads
                      PRIVATE Boost::url)
kickoff_set_defaults(kickoff_client)
