#!/usr/bin/env bash
# Installs the dependencies, checks the house rules of the sources
# (scripts/check-source.sh: formatting, function and file lengths),
# configures, builds and runs every test with ctest, printing the output of
# failing tests. Usage: scripts/test.sh
# Environment: BUILD_DIR (default build), KICKOFF_SANITIZE (e.g. address,undefined),
# JOBS (default: number of CPUs), FUZZ_SECONDS (default 20: each libFuzzer
# target of tests/fuzz runs that long after the tests, see scripts/fuzz.sh; 0 skips).
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/install-deps.sh
scripts/check-source.sh

build_dir=${BUILD_DIR:-build}
jobs=${JOBS:-$(nproc)}
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DKICKOFF_SANITIZE="${KICKOFF_SANITIZE:-}" -DKICKOFF_BUILD_TESTS=ON -DKICKOFF_BUILD_BENCH=ON
cmake --build "$build_dir" -j "$jobs"
(cd "$build_dir" && ctest --output-on-failure -j "$jobs" --timeout 600)
if [[ ${FUZZ_SECONDS:-20} != 0 ]]; then
  scripts/fuzz.sh "${FUZZ_SECONDS:-20}"
fi
