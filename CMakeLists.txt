cmake_minimum_required(VERSION 3.25)
project(kickoff VERSION 0.1.0 LANGUAGES CXX)

# Everything comes from the system (Debian packages): find_package only,
# nothing is downloaded during a build.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(KICKOFF_BUILD_TESTS "Build the unit and integration tests" ON)
option(KICKOFF_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(KICKOFF_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; see scripts/fuzz.sh)" OFF)
set(KICKOFF_SANITIZE "" CACHE STRING "Comma-separated sanitizers, e.g. address,undefined")
# Failpoints (core/failpoint.h) armable in the programs, for the crash
# matrix; without, every failpoint is a branch never taken.
option(KICKOFF_FAILPOINTS "Failpoints armable (on with the tests)" ${KICKOFF_BUILD_TESTS})

# Every program lands in build/bin, so that a worker finds minisim and
# minisim-team next to its own binary.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bin")

include(cmake/KickoffFlags.cmake)
include(cmake/Embed.cmake)

find_package(Threads REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(ZLIB REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)

add_subdirectory(core)
add_subdirectory(db)
add_subdirectory(analysis)
add_subdirectory(trainer)
add_subdirectory(client)
add_subdirectory(reports)
add_subdirectory(worker)
add_subdirectory(orchestrator)
add_subdirectory(cli)
add_subdirectory(sim)

if(KICKOFF_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(KICKOFF_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

if(KICKOFF_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
