#!/usr/bin/env bash
# A law library exports one symbol, its entry cranebench_law_v1 (cranebench_add_law: hidden
# visibility), and needs nothing the host would have to provide: every undefined symbol is one of
# the libraries it links (linked with --no-undefined). Usage: check_exports.sh LIBRARY...
set -euo pipefail
fail() {
  echo "FAIL: $*" >&2
  exit 1
}
for library in "$@"; do
  [ -f "$library" ] || fail "no $library"
  exports=$(nm -D --defined-only --format=posix "$library" | awk '{ print $1 }' | sort)
  [ "$exports" = cranebench_law_v1 ] || fail "$library exports: $(echo $exports)"
  mode=$(stat -c %a "$library")
  [ $((8#$mode & 8#022)) = 0 ] || fail "$library is group- or world-writable ($mode)"
  echo "ok: $library exports cranebench_law_v1 alone (mode $mode)"
done
