#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz with clang, AddressSanitizer and
# UndefinedBehaviorSanitizer (build-fuzz/), and runs each for SECONDS
# (default 60) from its seed corpus. Prints one line per target:
#   fuzz.TARGET: N executions in S s, C corpus entries
# and exits 1 on the first crash, leak, hang or sanitizer report (the input
# is kept as build-fuzz/crash-TARGET-*). Usage: scripts/fuzz.sh [SECONDS]
set -euo pipefail
cd "$(dirname "$0")/.."

seconds=${1:-60}
scripts/install-deps.sh

build_dir=${FUZZ_BUILD_DIR:-build-fuzz}
# Warnings are the g++ build's business; this build only looks for crashes.
env -u CI CC=clang-14 CXX=clang++-14 cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DKICKOFF_FUZZ=ON -DKICKOFF_BUILD_TESTS=OFF -DKICKOFF_BUILD_BENCH=OFF \
  -DKICKOFF_SANITIZE=address,undefined,fuzzer-no-link >/dev/null
cmake --build "$build_dir" -j "$(nproc)" --target fuzz_targets >/dev/null

# Seed corpora from the fixtures and configs (copied: libFuzzer adds to them).
seed() {
  local target=$1
  shift
  local dir="$build_dir/corpus/$target"
  mkdir -p "$dir"
  local f
  for f in "$@"; do
    cp "$f" "$dir/seed-$(basename "$(dirname "$f")")-$(basename "$f")"
  done
}
seed rcg_reader tests/fixtures/rcg/*.rcg
seed rcl_reader tests/fixtures/rcg/*.rcl
seed config configs/matchups/*.json configs/teams/*.json configs/servers/*.json
seed http_request tests/fuzz/seeds/http/*
seed api_json tests/fuzz/seeds/api/*
seed worker_messages tests/fuzz/seeds/worker/*
seed sequential tests/fuzz/seeds/sequential/*

status=0
for target in rcg_reader rcl_reader config http_request api_json worker_messages sequential; do
  dict=()
  if [[ -f tests/fuzz/${target%_json}.dict ]]; then
    dict=(-dict="tests/fuzz/${target%_json}.dict")
  fi
  log="$build_dir/fuzz-$target.log"
  if ! ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
      "$build_dir/bin/fuzz_$target" -max_total_time="$seconds" -timeout=20 -rss_limit_mb=2048 \
      -max_len=65536 -print_final_stats=1 "${dict[@]}" -artifact_prefix="$build_dir/crash-$target-" \
      "$build_dir/corpus/$target" >"$log" 2>&1; then
    echo "fuzz.$target: FAILED, see $log" >&2
    grep -E "ERROR|SUMMARY|runtime error|Test unit written" "$log" | head -20 >&2 || true
    status=1
    continue
  fi
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  corpus=$(find "$build_dir/corpus/$target" -type f | wc -l)
  echo "fuzz.$target: ${execs:-0} executions in $seconds s, $corpus corpus entries"
done
exit $status
