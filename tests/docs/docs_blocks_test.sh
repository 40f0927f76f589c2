#!/usr/bin/env bash
# Every code block of README.md and docs/*.md, run or checked, so that the
# documentation cannot go stale (issue 40). ctest runs it twice: `docs_blocks`
# (label docs) for every block but the real stack's, `docs_blocks_real` (label
# real) for those only, with KICKOFF_RCSS_PREFIX.
#
# Usage: tests/docs/docs_blocks_test.sh --source DIR --bin DIR [--real] [FILE.md...]
#
# A block's info string says what it is; anything else is refused:
#   ```sh / ```bash  executed by bash -e -o pipefail in a copy of the clone (every
#                    top-level entry linked, build/bin the built programs, also on
#                    PATH), with ./kickoff-data its own: the blocks of one file run
#                    in order in one such directory, so a kickoffd started in one
#                    block serves the next. Each has a time limit (60 s, or
#                    timeout=N); every process a file's blocks started is stopped
#                    at the file's end (each block runs in a session of its own).
#   ```json batch|teams|server   a whole config file, validated with
#                    `kickoff validate` (a batch against configs/teams/minisim.json,
#                    a registry against a batch of its first two teams, a profile
#                    under configs/matchups/demo.json; teams=PATH, server=PATH
#                    choose others).
#   ```text          output or a file layout, shown, not run; a `$ ` prompt line in
#                    it is refused (commands go in sh blocks).
# Words before the body's language options:
#   real             needs the real stack: run only with --real, skipped otherwise
#                    with one line; with --real and KICKOFF_RCSS_PREFIX unset the
#                    test says so and exits 77 (ctest: skipped).
#   shared-data      needs ../shared/data beside the clone: skipped, saying so,
#                    when it is absent.
#   no-run: REASON   not executed (REASON required): shell syntax checked, every
#                    program found, every repository path it names present, and
#                    each --flag it gives kickoff, kickoffd, kickoff-worker or a
#                    repository script found in that command's --help (scripts
#                    without --help: in their source).
# Relative links ([text](path#anchor)) must name a file that exists, and an
# anchor into a Markdown file one of its headings.
# Prints a line per block and a summary; exits 1 at the first failure, naming
# the file and line of the block.
set -uo pipefail

usage="usage: $0 --source DIR --bin DIR [--real] [FILE.md...]"
source_dir=
bin_dir=
real=0
files=()
while [ $# -gt 0 ]; do
  case "$1" in
    -h | --help) echo "$usage"; exit 0 ;;
    --source) source_dir=$2; shift 2 ;;
    --bin) bin_dir=$2; shift 2 ;;
    --real) real=1; shift ;;
    *) files+=("$1"); shift ;;
  esac
done
[ -n "$source_dir" ] && [ -n "$bin_dir" ] || { echo "$usage" >&2; exit 2; }
source_dir=$(cd "$source_dir" && pwd)
bin_dir=$(cd "$bin_dir" && pwd)
if [ ${#files[@]} -eq 0 ]; then
  files=("$source_dir/README.md" "$source_dir"/docs/*.md)
fi
if [ $real = 1 ] && [ -z "${KICKOFF_RCSS_PREFIX:-}" ]; then
  echo "docs_blocks_real: skipped: KICKOFF_RCSS_PREFIX is unset (a prefix of ../shared/rcss/build.sh; .ci/run sets it)"
  exit 77
fi

root=$(mktemp -d "${TMPDIR:-/tmp}/kickoff-docs.XXXXXX")
groups=()
stop_groups() {
  local g i
  for g in "${groups[@]}"; do kill -TERM -- "-$g" 2>/dev/null; done
  for i in $(seq 50); do
    local alive=0
    for g in "${groups[@]}"; do kill -0 -- "-$g" 2>/dev/null && alive=1; done
    [ $alive = 0 ] && break
    sleep 0.1
  done
  for g in "${groups[@]}"; do kill -KILL -- "-$g" 2>/dev/null; done
  groups=()
}
cleanup() { stop_groups; rm -rf "$root"; }
trap cleanup EXIT
trap 'exit 1' INT TERM

ran=0 validated=0 checked=0 skipped=0 shown=0 links=0
reasons=()
fail() {
  echo "FAIL $*"
  echo "docs_blocks: failed after $ran run, $validated validated, $checked checked without running, $skipped skipped"
  exit 1
}

# The GitHub anchor of each heading of a Markdown file, one a line.
anchors() {
  awk '/^ *```/ { fence = !fence; next } !fence && /^#+ / {
      h = $0; sub(/^#+ +/, "", h); h = tolower(h)
      gsub(/[^a-z0-9 _-]/, "", h); gsub(/ /, "-", h)
      n = seen[h]++; print (n ? h "-" n : h) }' "$1"
}

check_links() {
  local md=$1 rel=$2 dir target path anchor
  dir=$(dirname "$md")
  while IFS= read -r target; do
    case "$target" in http://* | https://* | mailto:*) continue ;; esac
    path=${target%%#*}
    anchor=
    [[ $target == *"#"* ]] && anchor=${target#*#}
    [ -z "$path" ] && path=$(basename "$md")
    [ -e "$dir/$path" ] || fail "$rel: the link ($target) names $path, which does not exist"
    if [ -n "$anchor" ] && [[ $path == *.md ]]; then
      anchors "$dir/$path" | grep -qxF -- "$anchor" || fail "$rel: the link ($target) names no heading of $path"
    fi
    links=$((links + 1))
  done < <(awk '/^ *```/ { fence = !fence; next } !fence' "$md" | grep -o '](\([^) ]*\))' | sed 's/^](//; s/)$//')
}

# The clone as the blocks see it: ROOT/clone with every top-level entry
# linked but build directories and data directories (a kickoff.db inside, or
# nightly.sh's reports), build/bin the programs under test, ../shared the
# clone's neighbour.
make_clone() {
  local clone=$1 entry
  mkdir -p "$clone/build"
  for entry in "$source_dir"/* "$source_dir"/.ci "$source_dir"/.clang-format; do
    case "$(basename "$entry")" in build | build-* | nightly) continue ;; esac
    [ -e "$entry/kickoff.db" ] && continue
    [ -e "$entry" ] && ln -s "$entry" "$clone/$(basename "$entry")"
  done
  ln -s "$bin_dir" "$clone/build/bin"
  [ -e "$source_dir/../shared" ] && [ ! -e "$(dirname "$clone")/shared" ] &&
    ln -s "$(cd "$source_dir/../shared" && pwd)" "$(dirname "$clone")/shared"
  return 0
}

# Runs FILE in CLONE under a time limit, in a session of its own.
run_block() {
  local where=$1 body=$2 clone=$3 limit=$4 out=$5 pid start rc
  start=$(date +%s)
  # The coordinator and token the commands find are this directory's own.
  (cd "$clone" && exec env -u KICKOFF_URL -u KICKOFF_TOKEN_FILE -u KICKOFF -u NIGHTLY_DIR \
    PATH="$bin_dir:$PATH" setsid bash -e -o pipefail "$body" >"$out" 2>&1 </dev/null) &
  pid=$!
  groups+=("$pid")
  while kill -0 "$pid" 2>/dev/null; do
    if [ $(($(date +%s) - start)) -ge "$limit" ]; then
      kill -TERM -- "-$pid" 2>/dev/null
      sleep 2
      kill -KILL -- "-$pid" 2>/dev/null
      wait "$pid" 2>/dev/null
      tail -n 40 "$out" | sed 's/^/  | /'
      fail "$where: the block did not finish within $limit s (timeout=N raises it)"
    fi
    sleep 0.2
  done
  wait "$pid"
  rc=$?
  if [ $rc -ne 0 ]; then
    tail -n 40 "$out" | sed 's/^/  | /'
    fail "$where: the block exited $rc"
  fi
  echo "ok   run       $where ($(($(date +%s) - start)) s)"
  ran=$((ran + 1))
}

# Does the help of a command (or a script's source) know FLAG?
knows_flag() {
  grep -qE -- "(^|[^-A-Za-z0-9])$2([^-A-Za-z0-9]|\$)" "$1"
}

# The static checks of a block that is not run: syntax, programs, paths, flags.
check_static() {
  local where=$1 body=$2 clone=$3 line seg words w i prog sub help
  bash -n "$body" 2>"$root/syntax.err" || { sed 's/^/  | /' "$root/syntax.err"; fail "$where: not valid shell"; }
  help="$root/help.txt"
  # Words before a command's program: assignments, a lone ( { !, exec, time, nohup, sudo.
  local prefix_word='^([A-Za-z_][A-Za-z0-9_]*=|[({!]+$|exec$|time$|nohup$|sudo$)'
  while IFS= read -r line; do
    line=$(sed -E 's/(^|[[:space:]])#.*$//' <<<"$line")
    while IFS= read -r seg; do
      read -ra words <<<"$seg"
      i=0
      while [ $i -lt ${#words[@]} ] && [[ ${words[$i]} =~ $prefix_word ]]; do
        i=$((i + 1))
      done
      [ $i -lt ${#words[@]} ] || continue
      prog=${words[$i]##[({]}
      case "$prog" in \$* | \"\$* | *'$('* | \~*) continue ;; esac
      [ -n "$prog" ] || continue
      if [[ $prog == */* ]]; then
        (cd "$clone" && [ -e "$prog" ]) || fail "$where: $prog does not exist"
      elif ! (cd "$clone" && PATH="$bin_dir:$PATH" type -t "$prog" >/dev/null); then
        fail "$where: $prog is neither a program on PATH nor a shell builtin"
      fi
      for w in "${words[@]:$((i + 1))}"; do
        w=${w%[:,;]}
        w=${w#[\"\']}
        w=${w%[\"\']}
        if [[ $w =~ ^(configs|scripts|docs|integrations|bench|tests|sim|analysis|core|cli|db|orchestrator|worker|trainer|client|ui|cmake|build/bin)/[^*{]*$ ]]; then
          (cd "$clone" && [ -e "$w" ]) || fail "$where: $w does not exist"
        fi
      done
      case "$(basename "$prog")" in
        kickoff)
          sub=()
          for w in "${words[@]:$((i + 1)):2}"; do [[ $w == -* ]] && break; sub+=("$w"); done
          [ "${sub[0]:-}" = report ] || sub=("${sub[@]:0:1}")
          (cd "$clone" && PATH="$bin_dir:$PATH" kickoff "${sub[@]}" --help) >"$help" 2>&1 ||
            fail "$where: kickoff ${sub[*]} --help failed: is that a command?" ;;
        kickoffd | kickoff-worker)
          (cd "$clone" && PATH="$bin_dir:$PATH" "$(basename "$prog")" --help) >"$help" 2>&1 ||
            fail "$where: $prog --help failed" ;;
        *)
          if [[ $prog == */* ]] && [ -f "$clone/$prog" ] && grep -q -- '--help)' "$clone/$prog"; then
            (cd "$clone" && "$prog" --help) >"$help" 2>&1 || fail "$where: $prog --help failed"
          elif [[ $prog == */* ]] && [ -f "$clone/$prog" ]; then
            cp "$clone/$prog" "$help"
          else
            continue
          fi ;;
      esac
      for w in "${words[@]:$((i + 1))}"; do
        [[ $w =~ ^--[a-z] ]] || continue
        w=${w%%=*}
        knows_flag "$help" "$w" || fail "$where: $prog does not know $w (not in its --help)"
      done
    done < <(sed -E 's/(&&|\|\||;|\||&)/\n/g' <<<"$line")
  done < <(sed -e ':a' -e '/\\$/N; s/\\\n//; ta' "$body")
}

# A json block: validated with `kickoff validate` as what its words say it is.
validate_json() {
  local where=$1 body=$2 kind=$3 teams=$4 server=$5 json="$root/block.json" a b
  cp "$body" "$json"
  case "$kind" in
    batch) set -- "$json" --teams "$teams" --server "$server" ;;
    teams)
      mapfile -t names < <(grep -oE '"name": *"[^"]*"' "$json" | sed -E 's/.*"([^"]*)"$/\1/')
      [ ${#names[@]} -ge 2 ] || fail "$where: a registry example needs two teams to be validated"
      a=${names[0]} b=${names[1]}
      printf '{"name": "docs", "matchups": [{"left": "%s", "right": "%s", "rounds": 1}]}\n' "$a" "$b" >"$root/docs-batch.json"
      set -- "$root/docs-batch.json" --teams "$json" --server "$server" ;;
    server) set -- "$source_dir/configs/matchups/demo.json" --teams "$teams" --server "$json" ;;
    *) fail "$where: a json block says what it is: \`\`\`json batch, teams or server" ;;
  esac
  "$bin_dir/kickoff" validate "$@" --syntax-only >"$root/validate.out" 2>&1 ||
    { sed 's/^/  | /' "$root/validate.out"; fail "$where: kickoff validate refused the $kind"; }
  echo "ok   validated $where ($kind)"
  validated=$((validated + 1))
}

for md in "${files[@]}"; do
  rel=${md#"$source_dir"/}
  check_links "$md" "$rel"
  clone="$root/$(tr '/.' '__' <<<"$rel")/clone"
  make_clone "$clone"
  blocks="$root/blocks"
  rm -rf "$blocks" && mkdir -p "$blocks"
  # One file per block (its fence's indentation taken off), and an index:
  # number, line of the opening fence, info string.
  awk -v dir="$blocks" '
    !open && /^ *```/ { open = 1; n++; indent = match($0, /[^ ]/) - 1
      info = $0; sub(/^ *```/, "", info); printf "%d\t%d\t%s\n", n, NR, info
      file = dir "/" n; printf "" > file; next }
    open && /^ *```[ ]*$/ { open = 0; close(file); next }
    open { line = $0; if (substr(line, 1, indent) ~ /^ *$/) line = substr(line, indent + 1); print line > file }
    END { if (open) printf "%d\t%d\tUNCLOSED\n", n, NR }' "$md" >"$blocks/index"
  while IFS=$'\t' read -r n at info; do
    where="$rel:$at"
    [ "$info" = UNCLOSED ] && fail "$where: a code block that is never closed"
    lang=${info%% *}
    [ "$lang" = "$info" ] && opts= || opts=${info#* }
    reason=
    if [[ $opts == *"no-run:"* ]]; then
      reason=$(sed -E 's/^ +| +$//g' <<<"${opts#*no-run:}")
      opts=${opts%%no-run:*}
      [ -n "$reason" ] || fail "$where: no-run needs a reason (\`\`\`sh no-run: why)"
    fi
    needs_real=0 needs_shared=0 limit=60 kind='' teams="$source_dir/configs/teams/minisim.json"
    server="$source_dir/configs/servers/minisim.json"
    for w in $opts; do
      case "$w" in
        real) needs_real=1 ;;
        shared-data) needs_shared=1 ;;
        timeout=[0-9]*) limit=${w#timeout=} ;;
        batch | teams | server) kind=$w ;;
        teams=*) teams="$source_dir/${w#teams=}" ;;
        server=*) server="$source_dir/${w#server=}" ;;
        *) fail "$where: unknown word \"$w\" in the info string \"$info\"" ;;
      esac
    done
    case "$lang" in
      sh | bash | json | text) ;;
      "") fail "$where: a code block needs an info string: sh, bash, json batch|teams|server or text" ;;
      *) fail "$where: unknown block language \"$lang\" (sh, bash, json or text)" ;;
    esac
    if [ "$lang" = text ]; then
      grep -qE '^\$ ' "$blocks/$n" && fail "$where: a text block with a \$ prompt: put the command in an sh block"
      shown=$((shown + 1))
      continue
    fi
    if [ $real = 1 ] && [ $needs_real = 0 ]; then continue; fi
    if [ $real = 0 ] && [ $needs_real = 1 ] && [ -z "$reason" ]; then
      echo "skip real      $where: needs the real stack (ctest -L real with KICKOFF_RCSS_PREFIX)"
      skipped=$((skipped + 1)) && reasons+=("$where: real stack")
      continue
    fi
    if [ $needs_shared = 1 ] && [ ! -d "$(dirname "$clone")/shared/data" ]; then
      echo "skip data      $where: needs ../shared/data beside the clone"
      skipped=$((skipped + 1)) && reasons+=("$where: no ../shared/data")
      continue
    fi
    if [ -n "$reason" ]; then
      [ "$lang" = json ] && fail "$where: a json block is always validated; no-run is for commands"
      check_static "$where" "$blocks/$n" "$clone"
      echo "ok   checked   $where (not run: $reason)"
      checked=$((checked + 1)) && reasons+=("$where: not run: $reason")
    elif [ "$lang" = json ]; then
      validate_json "$where" "$blocks/$n" "$kind" "$teams" "$server"
    else
      run_block "$where" "$blocks/$n" "$clone" "$limit" "$root/out.$n"
    fi
  done <"$blocks/index"
  stop_groups
done

echo "docs_blocks: ${#files[@]} files, $links links; $ran blocks run, $validated validated," \
  "$checked checked without running, $skipped skipped, $shown text blocks shown"
for r in "${reasons[@]}"; do echo "  $r"; done
