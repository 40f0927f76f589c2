#!/usr/bin/env bash
# Builds in Release and prints every headline figure of the project as
# "name: value unit" lines, appending each to bench/history.csv.
# Usage: scripts/bench.sh
# Environment: BENCH_BUILD_DIR (default build-release), BENCH_HISTORY (default
# bench/history.csv), BENCH_MACHINE (default: host name and CPU count).
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/install-deps.sh

build_dir=${BENCH_BUILD_DIR:-build-release}
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DKICKOFF_BUILD_TESTS=OFF -DKICKOFF_BUILD_BENCH=ON >/dev/null
cmake --build "$build_dir" -j "$(nproc)" >/dev/null

# Every line a benchmark prints that starts with a figure's name is also
# appended to bench/history.csv (BENCH_HISTORY), with the date, machine and
# commit; value and unit are its first two words when the first is a number
# (bench/README.md says what the columns hold).
history=${BENCH_HISTORY:-bench/history.csv}
machine=${BENCH_MACHINE:-"$(uname -n) ($(nproc) CPUs)"}
commit=$(git rev-parse --short HEAD 2>/dev/null || echo unknown)
if [[ $commit != unknown ]] && ! git diff --quiet HEAD 2>/dev/null; then
  commit="$commit-dirty"
fi
if [[ ! -s $history ]]; then
  echo "date,figure,value,unit,machine,commit,note" >"$history"
fi

for bench in "$build_dir"/bin/*_bench; do
  "$bench" | awk -v history="$history" -v date="$(date -u +%Y-%m-%d)" -v machine="$machine" \
    -v commit="$commit" '
    function csv(s) { gsub(/"/, "\"\"", s); return "\"" s "\"" }
    { print; fflush() }
    /^[a-z][a-z0-9_]*\.[A-Za-z0-9_.]+: / {
      at = index($0, ": "); name = substr($0, 1, at - 1); rest = substr($0, at + 2)
      n = split(rest, word, " "); value = ""; unit = ""
      if (word[1] ~ /^[-+]?[0-9][0-9.]*$/) { value = word[1]; if (n > 1) unit = word[2] }
      print date "," name "," value "," csv(unit) "," csv(machine) "," commit "," csv(rest) >> history
    }'
done
