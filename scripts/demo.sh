#!/usr/bin/env bash
# The main job: installs what it needs, builds, and runs configs/matchups/demo.json
# (Cyrus2017 and Cyrus2018 each against Helios2017, Gliders2016 and Oxsy2017,
# both sides, 36 matches) on minisim with `kickoff run`: a private coordinator,
# local workers, a progress line, and the results table at the end.
# Usage: scripts/demo.sh [extra kickoff run flags, e.g. --workers 4 --data DIR]
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/install-deps.sh
build_dir=${BUILD_DIR:-build}
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build "$build_dir" -j "$(nproc)" --target kickoff minisim minisim-team >/dev/null
exec "$build_dir"/bin/kickoff run configs/matchups/demo.json --teams configs/teams/minisim.json \
  --server configs/servers/minisim.json "$@"
