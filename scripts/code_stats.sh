#!/usr/bin/env bash
# The figures issue-style reviews of the code layout ask for, from the tracked files of a checkout
# (run it at the root; `git stash`/`git worktree` another commit to compare):
#   README lines, JSON Schema lines, the largest source files, functions over 80 lines
#   (Universal Ctags' end: field; tests/ left out), and the duplicate pairs when `duplicates`
#   (the workplace's tool) is on PATH.
set -euo pipefail
limit=${LONG_FUNCTION_LINES:-80}
echo "README.md lines: $(wc -l < README.md)"
echo "JSON Schema lines (scenarios/*.schema.json): $(cat scenarios/*.schema.json | wc -l)"
echo "largest source files (outside tests/):"
git ls-files '*.cpp' '*.hpp' '*.h' '*.c' | grep -v '^tests/' | xargs wc -l | grep -v ' total$' |
  sort -rn | head -3 | sed 's/^/  /'
echo "largest source files (tests/):"
git ls-files 'tests/*.cpp' 'tests/*.hpp' | xargs wc -l | grep -v ' total$' | sort -rn | head -3 |
  sed 's/^/  /'
long=$(git ls-files '*.cpp' '*.hpp' '*.h' '*.c' | grep -v '^tests/' |
  xargs ctags -x --_xformat='%N	%F	%n	%{end}' --kinds-C++=f --fields=+ne -o - 2>/dev/null |
  awk -F'\t' -v limit="$limit" '$4 != "" { n = $4 - $3 + 1; if (n > limit) print n, $2 ":" $3, $1 }' |
  sort -rn)
echo "functions over $limit lines (outside tests/): $(printf '%s' "$long" | grep -c . || true)"
printf '%s\n' "$long" | grep . | sed 's/^/  /' || true
if command -v duplicates > /dev/null; then
  echo "duplicate pairs: $(duplicates --seconds 120 | head -1)"
fi
