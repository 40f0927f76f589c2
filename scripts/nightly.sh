#!/usr/bin/env bash
# Nightly evaluation against a running kickoffd.
#
# Submits SPEC with the label nightly-<batch name>, waits for it, compares it
# with the previous batch of that label (kickoff report compare), writes the
# reports into NIGHTLY_DIR/<date>-batch<ID>/ and exits with compare's code:
# 0 nothing regressed, 3 a significant regression, 2 bad input, 1 when the
# coordinator could not be reached. The first night (no previous batch) exits
# 0 with the batch's own reports only. When SPEC has a "sequential" section,
# its decision is the exit code, every night: 0 H1 accepted (passed), 3 H0
# accepted (failed), 4 no decision (stopped at the maximum).
#
# Usage: scripts/nightly.sh SPEC TEAMS [SERVER]
# Environment: KICKOFF_URL and KICKOFF_TOKEN_FILE name the coordinator (as
# for every kickoff command); NIGHTLY_DIR (default ./nightly); KICKOFF, the
# kickoff binary (default: build/bin/kickoff of this checkout, else PATH).
#
# Files written: results.md (one row per match), table3.txt/.md (when the
# batch has a table3 report section), sprt.txt/.md (when it has a sequential
# test), compare.txt/.md (from the second night on), batch.txt (id, label,
# previous batch).
set -euo pipefail

usage="usage: scripts/nightly.sh SPEC TEAMS [SERVER]"
spec=${1:?$usage}
teams=${2:?$usage}
server=${3:-}
here=$(cd "$(dirname "$0")/.." && pwd)
kickoff=${KICKOFF:-$here/build/bin/kickoff}
if [ ! -x "$kickoff" ]; then
  kickoff=$(command -v kickoff || true)
fi
if [ -z "$kickoff" ]; then
  echo "nightly: no kickoff binary (build it, or set KICKOFF)" >&2
  exit 2
fi

args=("$spec" --teams "$teams")
if [ -n "$server" ]; then
  args+=(--server "$server")
fi
set +e
line=$("$kickoff" submit "${args[@]}" --label 'nightly-{name}')
rc=$?
set -e
if [ $rc -ne 0 ]; then
  exit $rc
fi
# "submitted batch 12 (demo, 36 matches, label nightly-demo)"
id=$(sed -n 's/^submitted batch \([0-9][0-9]*\) .*$/\1/p' <<<"$line")
label=$(sed -n 's/^.*, label \(.*\))$/\1/p' <<<"$line")
if [ -z "$id" ] || [ -z "$label" ]; then
  echo "nightly: unexpected answer from kickoff submit: $line" >&2
  exit 1
fi
echo "nightly: $line" >&2

# Progress on stderr; a batch with failed matches is still reported and compared.
"$kickoff" watch "$id" >&2 || true

dir="${NIGHTLY_DIR:-nightly}/$(date +%Y-%m-%d)-batch$id"
mkdir -p "$dir"
prev=$("$kickoff" batches --label "$label" --last 2 --format ids | sed -n 2p)
{
  echo "batch: $id"
  echo "label: $label"
  echo "previous: ${prev:-none}"
} >"$dir/batch.txt"
"$kickoff" results "$id" --format md >"$dir/results.md"
if "$kickoff" report table3 --batch "$id" >"$dir/table3.txt" 2>/dev/null; then
  "$kickoff" report table3 --batch "$id" --format md >"$dir/table3.md"
else
  rm -f "$dir/table3.txt"
fi
# A batch with a sequential test answers its own question: its decision is
# the night's exit code (0 H1 accepted, 3 H0 accepted, 4 no decision).
set +e
"$kickoff" report sprt "$id" >"$dir/sprt.txt" 2>/dev/null
sprt_rc=$?
set -e
if [ $sprt_rc -eq 2 ]; then
  rm -f "$dir/sprt.txt"
else
  "$kickoff" report sprt "$id" --format md >"$dir/sprt.md" || true
  cat "$dir/sprt.txt"
fi
if [ -z "$prev" ]; then
  echo "nightly: first batch labelled $label; reports in $dir" >&2
  if [ $sprt_rc -ne 2 ]; then
    exit $sprt_rc
  fi
  exit 0
fi
set +e
"$kickoff" report compare --batch "$id" --against "$prev" >"$dir/compare.txt"
rc=$?
"$kickoff" report compare --batch "$id" --against "$prev" --format md >"$dir/compare.md"
set -e
cat "$dir/compare.txt"
echo "nightly: batch $id against $prev: exit $rc; reports in $dir" >&2
exit $rc
