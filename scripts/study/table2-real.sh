#!/usr/bin/env bash
# The paper's Table 2 on real logs: the Helios schedule on the real stack,
# extracted in both samplings, trained, and printed beside the paper's rows.
#
# Usage: scripts/study/table2-real.sh [--matches N] [--data DIR] [--workers W]
#
#   --matches N  matches of the schedule (default 40; the paper's is 200):
#                Helios2017 against Gliders2016, Oxsy2017, Cyrus2017 and
#                Cyrus2018, N/8 rounds each with both sides (N a multiple of 8)
#   --data DIR   the data directory, kept for `kickoff report table2`
#                (default ./study-table2-real; it must not hold a batch yet)
#   --workers W  local worker slots (default 1: real matches in synch mode
#                take about 92 CPU-s each, and two at a time share 2 cores)
#
# Needs KICKOFF_RCSS_PREFIX (a prefix of ../shared/rcss/build.sh: rcssserver
# 19, helios-base and Cyrus2DBase). helios-base stands in for Helios2017,
# Gliders2016 and Oxsy2017, Cyrus2DBase for Cyrus2017 and Cyrus2018
# (configs/teams/study-table2-real.json): the teams of 2017-2018 are not
# available, so the Helios row is helios-base's passes against these.
#
# Time: a real match in synch mode takes about 190 CPU-s (docs/figures.md, real.batch):
# about 1.7 minutes a match with 1 slot on 2 cores, and about 38 matches an
# hour at most on 2 cores with more slots; then about 2 s of extraction a
# match and a few minutes of training (6 trainings: 3 levels x 2 samplings).
# Not a CI test.
#
# Afterwards: build/bin/kickoffd --data DIR & then build/bin/kickoff report
# table2 --batch 1 (or datasets, results 1).
set -euo pipefail

usage="usage: scripts/study/table2-real.sh [--matches N] [--data DIR] [--workers W]"
matches=40
data=./study-table2-real
workers=1
while [ $# -gt 0 ]; do
  case "$1" in
    --matches) matches=${2:?$usage}; shift 2 ;;
    --data) data=${2:?$usage}; shift 2 ;;
    --workers) workers=${2:?$usage}; shift 2 ;;
    -h|--help) echo "$usage"; exit 0 ;;
    *) echo "$usage" >&2; exit 2 ;;
  esac
done
if ! [[ "$matches" =~ ^[0-9]+$ ]] || [ "$matches" -lt 8 ] || [ $((matches % 8)) -ne 0 ]; then
  echo "table2-real: --matches must be a multiple of 8 (4 opponents, both sides), not $matches" >&2
  exit 2
fi
if [ -z "${KICKOFF_RCSS_PREFIX:-}" ]; then
  echo "table2-real: KICKOFF_RCSS_PREFIX is not set (a prefix built by ../shared/rcss/build.sh)" >&2
  exit 2
fi
here=$(cd "$(dirname "$0")/../.." && pwd)
kickoff=${KICKOFF:-$here/build/bin/kickoff}
if [ ! -x "$kickoff" ]; then
  echo "table2-real: no $kickoff (build first: cmake --build build)" >&2
  exit 2
fi
if [ -e "$data/kickoff.db" ]; then
  echo "table2-real: $data holds a study already (remove it, or give --data)" >&2
  exit 2
fi
mkdir -p "$data"
rounds=$((matches / 8))
spec="$data/table2-real.json"
cat >"$spec" <<JSON
{
  "name": "table2-real",
  "description": "The paper's Helios schedule, $matches of its 200 matches, on the real stack; pass and possession samples of Helios2017 at the three levels; the receiver network trained on each (scripts/study/table2-real.sh).",
  "server": {"profile": "rcssserver19"},
  "seed": 2017,
  "matchups": [
    {"left": "Helios2017", "right": "Gliders2016", "rounds": $rounds, "swap_sides": true},
    {"left": "Helios2017", "right": "Oxsy2017", "rounds": $rounds, "swap_sides": true},
    {"left": "Helios2017", "right": "Cyrus2017", "rounds": $rounds, "swap_sides": true},
    {"left": "Helios2017", "right": "Cyrus2018", "rounds": $rounds, "swap_sides": true}
  ],
  "limits": {"attempts": 2, "match_seconds": 0, "stall_seconds": 60},
  "extract": {"teams": ["Helios2017"], "levels": ["low", "mid", "high"],
              "sampling": ["pass", "possession"]},
  "train": {"teams": ["Helios2017"], "levels": ["low", "mid", "high"]},
  "report": {"kind": "table2"}
}
JSON
minutes=$((matches * 100 / 60 / workers))
if [ $((matches * 60 / 38)) -gt $minutes ]; then
  minutes=$((matches * 60 / 38))  # the CPU limit of 2 cores
fi
echo "table2-real: $matches real matches ($rounds rounds a pairing, both sides), $workers slot(s);" \
  "about $minutes minutes of matches on 2 cores, then extraction and 6 trainings" >&2
start=$(date +%s)
set +e
"$kickoff" run "$spec" --teams "$here/configs/teams/study-table2-real.json" \
  --server "$here/configs/servers/rcssserver19.json" --workers "$workers" --data "$data"
rc=$?
set -e
if [ $rc -eq 2 ]; then
  exit 2  # bad input: kickoff run said what and where
fi
echo
cat <<'PAPER'
The paper (Table 2, top-1 on its 50,000 samples of 200 games per team, by the public extractor):
team          low (92)   mid (352)   high (385)
Helios2017    81 %       84 %        90 %
Gliders2016   78 %       82 %        89 %
Cyrus2017     74 %       81 %        85 %
and "90 % among the two highest scores" (top-2) at the high level.
PAPER
echo
echo "table2-real: done in $(( ($(date +%s) - start) / 60 )) minutes; data kept in $data" \
  "(kickoffd --data $data, then kickoff report table2 --batch 1)" >&2
exit $rc
