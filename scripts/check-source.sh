#!/usr/bin/env bash
# The house rules of the sources, checked (docs/building.md, "House rules"):
#   - every C++ file as the repository's .clang-format writes it
#     (clang-format --dry-run --Werror);
#   - no function over 120 lines, and fewer than 10 over 80 (measured by
#     universal-ctags from a function's first line to its last), each of
#     those saying why in a comment just above it ("Long on purpose: ...");
#   - no file outside sim/ over 600 lines.
# Prints what breaks a rule and exits 1; prints the functions over 80 lines
# either way. Usage: scripts/check-source.sh
set -euo pipefail
cd "$(dirname "$0")/.."

mapfile -t files < <(git ls-files '*.cc' '*.h')
status=0

unformatted=()
for f in "${files[@]}"; do
  if ! clang-format --dry-run --Werror "$f" >/dev/null 2>&1; then
    unformatted+=("$f")
  fi
done
if ((${#unformatted[@]} > 0)); then
  echo "check-source: ${#unformatted[@]} files differ from .clang-format (clang-format -i FILE):"
  printf '  %s\n' "${unformatted[@]}"
  status=1
fi

lengths=$(ctags --fields=+ne --c++-kinds=f -o - "${files[@]}" 2>/dev/null |
  awk -F'\t' '{ line = ""; end = "";
      for (i = 4; i <= NF; i++) { if ($i ~ /^line:/) line = substr($i, 6); if ($i ~ /^end:/) end = substr($i, 5) }
      if (line != "" && end != "") print end - line + 1 "\t" $2 ":" line "\t" $1 }' | sort -rn)
over80=$(awk -F'\t' '$1 > 80' <<<"$lengths")
over120=$(awk -F'\t' '$1 > 120' <<<"$lengths")
n80=$(grep -c . <<<"$over80" || true)
echo "check-source: $n80 functions over 80 lines (fewer than 10 allowed):"
[[ -n $over80 ]] && sed 's/^/  /' <<<"$over80"
unexplained=()
while IFS=$'\t' read -r _ where _; do
  [[ -z $where ]] && continue
  file=${where%%:*}
  line=${where##*:}
  if ! sed -n "$((line > 4 ? line - 4 : 1)),$((line - 1))p" "$file" | grep -qi 'long on purpose'; then
    unexplained+=("$where")
  fi
done <<<"$over80"
if ((${#unexplained[@]} > 0)); then
  echo "check-source: functions over 80 lines that do not say why (a comment above with \"Long on purpose: ...\"):"
  printf '  %s\n' "${unexplained[@]}"
  status=1
fi
if [[ -n $over120 ]]; then
  echo "check-source: functions over 120 lines:"
  sed 's/^/  /' <<<"$over120"
  status=1
fi
if ((n80 >= 10)); then
  status=1
fi

long_files=$(for f in "${files[@]}"; do
  [[ $f == sim/* ]] && continue
  n=$(wc -l <"$f")
  ((n > 600)) && echo "$n $f"
done | sort -rn || true)
if [[ -n $long_files ]]; then
  echo "check-source: files over 600 lines outside sim/:"
  sed 's/^/  /' <<<"$long_files"
  status=1
fi
exit $status
