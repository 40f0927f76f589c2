#!/usr/bin/env bash
# Builds in Release and prints every headline figure of the project as
# "name: value unit" lines. Usage: scripts/bench.sh
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/install-deps.sh

build_dir=${BENCH_BUILD_DIR:-build-release}
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DKICKOFF_BUILD_TESTS=OFF -DKICKOFF_BUILD_BENCH=ON >/dev/null
cmake --build "$build_dir" -j "$(nproc)" >/dev/null

for bench in "$build_dir"/bin/*_bench; do
  "$bench"
done
