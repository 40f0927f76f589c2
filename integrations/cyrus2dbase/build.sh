#!/bin/sh
# Build the Cyrus2DBase variant that marks with kickoff's receiver model
# (integrations/cyrus2dbase/README.md) against the librcsc of a prefix made
# by ../shared/rcss/build.sh, into PREFIX/teams/cyrus2dbase-kickoff/.
#
# Usage: integrations/cyrus2dbase/build.sh PREFIX [JOBS]
#
# It unpacks the Cyrus2DBase and CppDNN snapshots of ../shared/rcss (beside
# the checkout, or $KICKOFF_RCSS_SOURCES), applies cyrus2dbase-kickoff.patch,
# copies the kit (integrations/librcsc/*.h, trainer/predict.h) into the tree's
# kickoff/ directory and builds it with ../shared/rcss/cyrus2dbase.sh PREFIX
# SRCDIR JOBS cyrus2dbase-kickoff (the snapshot's own recipe, installed beside
# the unmodified team). The tree is kept in PREFIX/src/cyrus2dbase-kickoff and
# only files whose content changed are replaced, so a rebuild after a change
# of the patch or the kit compiles the changed files only.
#
# Idempotent: returns at once when PREFIX/teams/cyrus2dbase-kickoff/.kickoff-stamp
# holds the sha256 of the patch, the kit, these scripts, the snapshots and the
# prefix's own stamp. Runs hold a lock (PREFIX/.cyrus2dbase-kickoff.lock), so
# concurrent calls build once.
#
# Afterwards PREFIX/teams/cyrus2dbase-kickoff/start.sh takes the team's usual
# options (-h HOST -p PORT -P OLCOACH_PORT -t NAME ...) and
#   --kickoff-model FILE            mark by Eq. 2 with that model (without: Eq. 1)
#   --kickoff-dump-features PREFIX  each player writes PREFIX.<side><unum>.csv
set -eu

if [ $# -lt 1 ]; then
  echo "usage: $0 PREFIX [JOBS]" >&2
  exit 2
fi
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
PREFIX=$(cd "$1" && pwd)
JOBS=${2:-$(nproc)}
SOURCES=${KICKOFF_RCSS_SOURCES:-$ROOT/../shared/rcss}
if [ ! -d "$SOURCES" ]; then
  SOURCES=$(cd "$ROOT/../.." && pwd)/shared/rcss  # a worktree of /work/main
fi
RECIPE="$SOURCES/cyrus2dbase.sh"
PATCH="$HERE/cyrus2dbase-kickoff.patch"
TEAM=cyrus2dbase-kickoff
TEAMDIR="$PREFIX/teams/$TEAM"

for f in "$RECIPE" "$PATCH" "$ROOT/trainer/predict.h"; do
  if [ ! -f "$f" ]; then
    echo "$0: $f not found" >&2
    exit 2
  fi
done
cyrus_tgz=$(ls "$SOURCES"/Cyrus2DBase-*.tar.gz 2>/dev/null | head -n 1)
cppdnn_tgz=$(ls "$SOURCES"/CppDNN-*.tar.gz 2>/dev/null | head -n 1)
if [ -z "$cyrus_tgz" ] || [ -z "$cppdnn_tgz" ]; then
  echo "$0: the Cyrus2DBase and CppDNN snapshots are not in $SOURCES" >&2
  exit 2
fi
if [ ! -f "$PREFIX/include/rcsc/types.h" ]; then
  echo "$0: librcsc not found under $PREFIX (run ../shared/rcss/build.sh PREFIX first)" >&2
  exit 2
fi

KIT="$ROOT/integrations/librcsc"
stamp=$( (cat "$PATCH" "$KIT"/*.h "$ROOT/trainer/predict.h" "$0" "$RECIPE" "$cyrus_tgz" "$cppdnn_tgz"
          cat "$PREFIX/.stamp" 2>/dev/null || true) | sha256sum | cut -c1-64)
if [ -f "$TEAMDIR/.kickoff-stamp" ] && [ "$(cat "$TEAMDIR/.kickoff-stamp")" = "$stamp" ]; then
  exit 0
fi

exec 9>"$PREFIX/.$TEAM.lock"
flock 9
if [ -f "$TEAMDIR/.kickoff-stamp" ] && [ "$(cat "$TEAMDIR/.kickoff-stamp")" = "$stamp" ]; then
  exit 0  # built by the run that held the lock
fi

STAGE=$(mktemp -d)
trap 'rm -rf "$STAGE"' EXIT
mkdir -p "$STAGE/Cyrus2DBase" "$STAGE/CppDNN"
tar -xzf "$cyrus_tgz" -C "$STAGE/Cyrus2DBase" --strip-components=1
tar -xzf "$cppdnn_tgz" -C "$STAGE/CppDNN" --strip-components=1
(cd "$STAGE/Cyrus2DBase" && patch -p1 --quiet --forward <"$PATCH") || {
  echo "$0: $PATCH does not apply to $(basename "$cyrus_tgz")" >&2
  exit 1
}
mkdir -p "$STAGE/Cyrus2DBase/kickoff/integrations/librcsc" "$STAGE/Cyrus2DBase/kickoff/trainer"
cp "$KIT"/*.h "$STAGE/Cyrus2DBase/kickoff/integrations/librcsc/"
cp "$ROOT/trainer/predict.h" "$STAGE/Cyrus2DBase/kickoff/trainer/"

# Into the kept tree, replacing only what changed (new times: ninja rebuilds
# those). cyrus2dbase.sh edits two files for newer librcsc; compared with
# the snapshot's, they are replaced and edited again each time.
TREE="$PREFIX/src/$TEAM"
mkdir -p "$TREE"
(cd "$STAGE" && find Cyrus2DBase CppDNN -type f) | while IFS= read -r f; do
  if ! cmp -s "$STAGE/$f" "$TREE/$f"; then
    mkdir -p "$TREE/$(dirname "$f")"
    cp "$STAGE/$f" "$TREE/$f"
  fi
done

rm -f "$TEAMDIR/.kickoff-stamp"
sh "$RECIPE" "$PREFIX" "$TREE" "$JOBS" "$TEAM"

# The variant's options reach the team's start script.
"$TEAMDIR/start.sh" --help 2>&1 | grep -q -- '--kickoff-model' \
  || { echo "$0: $TEAMDIR/start.sh does not take --kickoff-model" >&2; exit 1; }
echo "$stamp" >"$TEAMDIR/.kickoff-stamp"
echo "installed the kickoff variant of Cyrus2DBase into $TEAMDIR"
