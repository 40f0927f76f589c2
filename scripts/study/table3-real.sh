#!/usr/bin/env bash
# The paper's Table 3 on real teams: configs/matchups/real-experiment-2018.json
# (cyrus2017-real and cyrus2018-real, the Cyrus2DBase variant of
# integrations/cyrus2dbase without and with the receiver model in its marking,
# against helios-base and the unmodified Cyrus2DBase), end to end through a
# kickoffd and a kickoff-worker of its own, printed beside the paper's table.
#
# Usage: scripts/study/table3-real.sh [--phase1 N] [--phase2-max M] [--data DIR]
#                                     [--workers W] [--half-time S]
#
#   --phase1 N      phase-1 matches per opponent, cyrus2017-real against it
#                   (default 4: 2 rounds with both sides; even, pairs, and at
#                   least 4: training splits an opponent's matches, 3 at least)
#   --phase2-max M  at most M phase-2 matches in all (default 64: 8 rounds with
#                   both sides for each of the 4 pairings; a multiple of 8);
#                   the sequential test stops the batch earlier if it decides
#   --data DIR      the data directory (default ./study-table3-real). Run again
#                   with the same DIR, the study resumes where it stopped (the
#                   batch is kept in DIR/kickoff.db; the flags must be the same)
#   --workers W     local worker slots (default 2)
#   --half-time S   halves of S seconds (server::half_time) instead of full
#                   matches: for tests only, the table is then not the paper's
#
# Needs KICKOFF_RCSS_PREFIX: a prefix of ../shared/rcss/build.sh with
# integrations/cyrus2dbase/build.sh PREFIX run on it (teams/cyrus2dbase-kickoff).
#
# Time (defaults, 2 cores): 72 full matches of about 92 CPU-s each (the server
# and every process of both teams' trees), about 40 an hour with 2 slots (the
# helios-base null test reached 55% of the CPU limit), the extraction (seconds
# a match) and two trainings (about a minute each): about 1 hour 50 minutes.
#
# Exit: 0 when the study ended (whatever its verdict), 1 when matches failed,
# 2 on bad input; the sequential verdict is printed, and `kickoff report sprt 1
# --data DIR` returns it as its exit code.
set -euo pipefail

usage="usage: scripts/study/table3-real.sh [--phase1 N] [--phase2-max M] [--data DIR] [--workers W] [--half-time S]"
phase1=4
phase2=64
data=./study-table3-real
workers=2
half_time=
while [ $# -gt 0 ]; do
  case "$1" in
    --phase1) phase1=${2:?$usage}; shift 2 ;;
    --phase2-max) phase2=${2:?$usage}; shift 2 ;;
    --data) data=${2:?$usage}; shift 2 ;;
    --workers) workers=${2:?$usage}; shift 2 ;;
    --half-time) half_time=${2:?$usage}; shift 2 ;;
    -h|--help) echo "$usage"; exit 0 ;;
    *) echo "$usage" >&2; exit 2 ;;
  esac
done
fail() { echo "table3-real: $*" >&2; exit 2; }
number() { [[ "$1" =~ ^[1-9][0-9]*$ ]]; }
number "$phase1" && [ $((phase1 % 2)) -eq 0 ] && [ "$phase1" -ge 4 ] ||
  fail "--phase1 must be an even number of at least 4 (matches per opponent, both sides; training splits by match and needs 3), not $phase1"
number "$phase2" && [ $((phase2 % 8)) -eq 0 ] ||
  fail "--phase2-max must be a positive multiple of 8 (2 variants x 2 opponents x both sides), not $phase2"
number "$workers" || fail "--workers must be a positive number, not $workers"
[ -z "$half_time" ] || number "$half_time" || fail "--half-time must be a positive number of seconds, not $half_time"
[ -n "${KICKOFF_RCSS_PREFIX:-}" ] ||
  fail "KICKOFF_RCSS_PREFIX is not set (a prefix of ../shared/rcss/build.sh with integrations/cyrus2dbase/build.sh run on it)"
[ -x "$KICKOFF_RCSS_PREFIX/teams/cyrus2dbase-kickoff/start.sh" ] ||
  fail "$KICKOFF_RCSS_PREFIX/teams/cyrus2dbase-kickoff/start.sh is missing (run integrations/cyrus2dbase/build.sh $KICKOFF_RCSS_PREFIX)"
command -v jq >/dev/null || fail "jq is missing (apt-get install jq; scripts/install-deps.sh installs it)"
here=$(cd "$(dirname "$0")/../.." && pwd)
bin=${KICKOFF_BIN:-$here/build/bin}
for b in kickoff kickoffd kickoff-worker; do
  [ -x "$bin/$b" ] || fail "no $bin/$b (build first: cmake --build build)"
done
teams=$here/configs/teams/rcss-kickoff.json
server=$here/configs/servers/rcssserver19.json
mkdir -p "$data"
data=$(cd "$data" && pwd)
spec=$data/real-experiment-2018.json

# The shipped spec with the study's sizes: phase-1 rounds, phase-2 rounds
# (the sequential test's maximum), and the cut halves of --half-time.
jq --argjson r1 $((phase1 / 2)) --argjson r2 $((phase2 / 8)) --arg ht "$half_time" '
  .name = "real-experiment-2018" |
  .matchups |= map(if (.after_training // false) or has("models") then .rounds = $r2
                   else .rounds = $r1 end) |
  if $ht == "" then . else .server.options = {"server::half_time": ($ht | tonumber)} end
' "$here/configs/matchups/real-experiment-2018.json" >"$spec.new"
if [ -e "$data/kickoff.db" ]; then
  cmp -s "$spec" "$spec.new" ||
    fail "$data holds a study of other sizes ($spec; give the same flags, or another --data)"
  rm -f "$spec.new"
else
  mv "$spec.new" "$spec"
fi
"$bin/kickoff" validate "$spec" --teams "$teams" --server "$server" >&2 || exit 2

pids=()
# Newest first: the watch, then the worker (which gives its leases back to
# kickoffd), then kickoffd.
cleanup() {
  for ((i = ${#pids[@]} - 1; i >= 0; --i)); do
    kill -TERM "${pids[i]}" 2>/dev/null || true
    wait "${pids[i]}" 2>/dev/null || true
  done
}
trap cleanup EXIT
trap 'exit 130' INT TERM
rm -f "$data/kickoffd.addr"
"$bin/kickoffd" --data "$data" --listen 127.0.0.1:0 2>>"$data/kickoffd.log" &
pids+=($!)
for _ in $(seq 100); do
  [ -s "$data/kickoffd.addr" ] && break
  kill -0 "${pids[0]}" 2>/dev/null || fail "kickoffd did not start (see $data/kickoffd.log)"
  sleep 0.1
done
[ -s "$data/kickoffd.addr" ] || fail "kickoffd wrote no $data/kickoffd.addr in 10 s (see $data/kickoffd.log)"
export KICKOFF_URL="http://$(cat "$data/kickoffd.addr")" KICKOFF_TOKEN_FILE=$data/token
"$bin/kickoff-worker" --coordinator "$KICKOFF_URL" --token-file "$data/token" --slots "$workers" \
  --work-dir "$data/worker" --name table3-real --release-on-term 2>>"$data/worker.log" &
pids+=($!)

start=$(date +%s)
batch=$("$bin/kickoff" batches --label table3-real --format ids --last 1)
if [ -z "$batch" ]; then
  echo "table3-real: phase 1 of $((2 * phase1)) matches, then training, then at most $phase2 matches" \
    "under the sequential test, on $workers slot(s); data in $data" >&2
  "$bin/kickoff" submit "$spec" --teams "$teams" --server "$server" --label table3-real >&2
  batch=$("$bin/kickoff" batches --label table3-real --format ids --last 1)
else
  echo "table3-real: resuming batch $batch in $data" >&2
fi
# In the background, so that SIGTERM or Ctrl-C stops the study at once (a
# trap runs only once the foreground command has returned; `wait` returns
# at the signal): the worker gives its leases back, and a later run resumes.
"$bin/kickoff" watch "$batch" &
pids+=($!)
set +e
wait $!
rc=$?
set -e
echo
echo "Receiver models of phase 1 (top-1 / top-2 on held-out matches):"
"$bin/kickoff" report table2 --batch "$batch" || true
echo
"$bin/kickoff" report table3 --batch "$batch" || true
echo
cat <<'PAPER'
The paper's Table 3 (the CYRUS team against each opponent, mean goals as the paper prints them):
opponent      Cyrus2017    Cyrus2018
Helios2017    3.1 - 0.8    2.1 - 0.9
Gliders2016   3.7 - 1.1    1.89 - 1.3
Oxsy2017      2.8 - 0.75   1.39 - 1.1
Here the opponents are helios-base and Cyrus2DBase (the teams of 2016-2017 are not public).
PAPER
echo "table3-real: $(( ($(date +%s) - start) / 60 )) minutes this run; data kept in $data" \
  "(kickoff results $batch --data $data, report table3 --batch $batch --data $data)" >&2
[ $rc -eq 0 ] || exit 1
