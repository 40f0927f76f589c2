#!/usr/bin/env bash
# Are the features in the agent the features of the log? One real match of the
# Cyrus2DBase variant (cyrus2017-real, integrations/cyrus2dbase) on the left
# against helios-base, its players dumping the features they compute
# (--kickoff-dump-features); the same match's log extracted with
# `kickoff extract --sampling possession --level high`; the rows joined on
# (cycle, holder's side, holder's unum), each player's row against the log's,
# and per feature group of ../shared/docs/dataset-spec.md the rows compared
# and the largest and mean absolute difference.
#
# Two views: `fullstate` (server::fullstate_l on: the agents see the world
# without noise, so the features must be the log's within its precision) and
# `noisy` (the agents' own view: how far the model's inputs in a real game are
# from the inputs it was trained on).
#
# Usage: scripts/study/features-in-agent.sh [--view fullstate|noisy|both]
#                                           [--half-time S] [--data DIR] [--tables-only]
#
#   --view       which matches to play (default both)
#   --half-time  halves of S seconds (default 300: a full match)
#   --data       where the matches, logs, dumps and shards go (default
#                ./study-features-in-agent; each view in DIR/VIEW, replaced)
#   --tables-only  print the tables again from the matches kept in DIR
#
# Needs KICKOFF_RCSS_PREFIX with integrations/cyrus2dbase/build.sh run on it.
# Exit: 0 when every table was made and, for fullstate, every joined row is
# within the tolerance (1e-3 in every normalised feature: the log prints
# positions to 4 decimals, 1e-4 m / 52.5 after normalisation, and velocities
# to 4 as well; the agent's fullstate is rounded the same way), 1 when a
# fullstate row is outside it or no row joined, 2 on bad input.
set -euo pipefail

usage="usage: scripts/study/features-in-agent.sh [--view fullstate|noisy|both] [--half-time S] [--data DIR] [--tables-only]"
tables_only=0
view=both
half_time=300
data=./study-features-in-agent
while [ $# -gt 0 ]; do
  case "$1" in
    --view) view=${2:?$usage}; shift 2 ;;
    --half-time) half_time=${2:?$usage}; shift 2 ;;
    --data) data=${2:?$usage}; shift 2 ;;
    --tables-only) tables_only=1; shift ;;
    -h|--help) echo "$usage"; exit 0 ;;
    *) echo "$usage" >&2; exit 2 ;;
  esac
done
fail() { echo "features-in-agent: $*" >&2; exit 2; }
case "$view" in fullstate|noisy|both) ;; *) fail "--view must be fullstate, noisy or both, not $view" ;; esac
[[ "$half_time" =~ ^[1-9][0-9]*$ ]] || fail "--half-time must be a positive number of seconds, not $half_time"
[ -n "${KICKOFF_RCSS_PREFIX:-}" ] ||
  fail "KICKOFF_RCSS_PREFIX is not set (a prefix of ../shared/rcss/build.sh with integrations/cyrus2dbase/build.sh run on it)"
[ -x "$KICKOFF_RCSS_PREFIX/teams/cyrus2dbase-kickoff/start.sh" ] ||
  fail "$KICKOFF_RCSS_PREFIX/teams/cyrus2dbase-kickoff/start.sh is missing (run integrations/cyrus2dbase/build.sh $KICKOFF_RCSS_PREFIX)"
command -v jq >/dev/null || fail "jq is missing (apt-get install jq; scripts/install-deps.sh installs it)"
here=$(cd "$(dirname "$0")/../.." && pwd)
kickoff=${KICKOFF_BIN:-$here/build/bin}/kickoff
[ -x "$kickoff" ] || fail "no $kickoff (build first: cmake --build build)"
mkdir -p "$data"
data=$(cd "$data" && pwd)

# The join and the table: shards first (key -> the row's numbers), then the
# dumps (each row against the shard row of its key). Groups by column name.
compare() {
  awk -F, -v view="$1" '
    function group(n) {
      if (n == "passer_ball_dist") return "holder to ball"
      if (n ~ /^ball_[xy]$/) return "ball position"
      if (n ~ /^ball_v[xy]$/) return "ball velocity"
      if (n ~ /^(tm|op)[0-9]+_[xy]$/) return "player positions"
      if (n ~ /^(tm|op)[0-9]+_v[xy]$/) return "player velocities"
      if (n ~ /^ball_pt[0-9]+_/) return "ball to reference points"
      if (n ~ /^ball_(tm|op)[0-9]+_/) return "ball to players"
      if (n ~ /^(tm|op)[0-9]+_pt[0-9]+_dist$/) return "players to reference points"
      if (n ~ /_free_angle$/) return "free angles"
      if (n ~ /_min_tm_dist$/) return "nearest team-mate"
      if (n ~ /_min_op_dist$/) return "nearest opponent"
      return ""
    }
    FNR == 1 {
      shard = (FILENAME ~ /\.possession\.high\.csv$/)
      for (i = 1; i <= NF; ++i) { col[i] = $i; g[i] = group($i) }
      next
    }
    shard { key = $2 "," $3 "," $6; row[key] = $0; ++shard_rows; next }
    {
      ++dump_rows
      key = $2 "," $3 "," $6
      if (!(key in row)) { ++unjoined; next }
      ++joined
      split(row[key], s, ",")
      bad = 0
      for (i = 7; i <= NF; ++i) {
        if (g[i] == "") continue
        # A slot present in one view and missing (-2) in the other is counted
        # apart: its difference is that of a placeholder, not a measurement.
        if (($i == -2) != (s[i] == -2)) { ++absent[g[i]]; bad = 1; continue }
        d = $i - s[i]; if (d < 0) d = -d
        n[g[i]]++; sum[g[i]] += d
        if (d > max[g[i]]) max[g[i]] = d
        if (d > 1e-3) bad = 1
      }
      outside += bad
      seen[key] = 1
    }
    END {
      for (k in seen) ++keys
      printf "%s: %d dumped rows (%d players), %d joined to the log'"'"'s %d possession rows at %d of them (%d not in the log: cycles the extractor drops)\n", \
        view, dump_rows, players, joined, shard_rows, keys, unjoined
      printf "%-28s %8s %12s %12s %10s\n", "feature group", "values", "max |diff|", "mean |diff|", "one -2"
      split("holder to ball,ball position,ball velocity,player positions,player velocities,ball to reference points,ball to players,players to reference points,free angles,nearest team-mate,nearest opponent", order, ",")
      for (o = 1; o in order; ++o) {
        k = order[o]
        if (n[k] + absent[k] > 0)
          printf "%-28s %8d %12.6f %12.6f %10d\n", k, n[k], max[k], n[k] ? sum[k] / n[k] : 0, absent[k]
      }
      printf "values: both views have the slot; one -2: a slot (player) one view has and the other has not\n"
      printf "rows with a feature off by more than 1e-3 or a slot in one view only: %d of %d\n", outside, joined
      if (joined == 0) exit 3
      exit (outside > 0) ? 4 : 0
    }
  ' players="$2" "${@:3}"
}

play() {
  local v=$1 dir=$data/$1
  [ $tables_only -eq 0 ] || { table "$v"; return; }
  rm -rf "$dir"
  mkdir -p "$dir/dump" "$dir/shards"
  jq --arg dump "$dir/dump/agent" '
    .teams += [.teams[] | select(.name == "cyrus2017-real") |
               .name = "cyrus2017-dump" | .argv += ["--kickoff-dump-features", $dump]]
  ' "$here/configs/teams/rcss-kickoff.json" >"$dir/teams.json"
  local full=false
  [ "$v" = fullstate ] && full=true
  jq -n --argjson ht "$half_time" --argjson full "$full" '{
    name: "features-in-agent",
    description: "scripts/study/features-in-agent.sh: one match of the Cyrus2DBase variant dumping its features",
    server: {profile: "rcssserver19",
             options: {"server::half_time": $ht, "server::fullstate_l": $full}},
    seed: 38,
    matchups: [{left: "cyrus2017-dump", right: "HeliosBase", rounds: 1}],
    limits: {attempts: 1, match_seconds: 0, stall_seconds: 60}
  }' >"$dir/spec.json"
  echo "features-in-agent: $v: one match (halves of $half_time s), data in $dir" >&2
  "$kickoff" run "$dir/spec.json" --teams "$dir/teams.json" \
    --server "$here/configs/servers/rcssserver19.json" --workers 1 --data "$dir/run" >"$dir/run.txt" ||
    { cat "$dir/run.txt" >&2; fail "$v: the match did not complete (see $dir/run.txt)"; }
  local log
  log=$(find "$dir/run/artifacts" -name 'game.rcg.gz' | head -1)
  [ -n "$log" ] || fail "$v: the match left no game.rcg.gz under $dir/run/artifacts"
  "$kickoff" extract "$log" --team CYRUS2017 --team HELIOS_BASE --level high --sampling possession \
    --out "$dir/shards" >"$dir/extract.txt"
  table "$v"
}

# The table of view $1 from DIR/VIEW's shards and dumps.
table() {
  local v=$1 dir=$data/$1
  local shards=("$dir"/shards/*.possession.high.csv) dumps=("$dir"/dump/agent.*.csv)
  [ -e "${shards[0]}" ] || fail "$v: the extractor wrote no possession shard (see $dir/extract.txt)"
  [ -e "${dumps[0]}" ] || fail "$v: no player dumped its features (no $dir/dump/agent.*.csv)"
  set +e
  compare "$v" "${#dumps[@]}" "${shards[@]}" "${dumps[@]}" | tee "$dir/table.txt"
  local rc=${PIPESTATUS[0]}
  set -e
  echo
  if [ "$v" = fullstate ] && [ "$rc" -ne 0 ]; then
    return 1
  fi
  [ "$rc" -ne 3 ] || return 1
}

status=0
if [ "$view" != noisy ]; then play fullstate || status=1; fi
if [ "$view" != fullstate ]; then play noisy || status=1; fi
exit $status
