#!/usr/bin/env bash
# End-to-end test of tools/plot_tune.py on the log of a short `cranebench tune` (12 evaluations of
# one 2 s run), on a log with a torn last line, and on bad input.
#   test_plot_tune.sh CRANEBENCH_BINARY SOURCE_DIR
# Exit 0 pass, 1 fail, 77 skip (Debian's /usr/bin/python3 lacks matplotlib).
set -u

bin=${1:?usage: test_plot_tune.sh CRANEBENCH_BINARY SOURCE_DIR}
src=${2:?usage: test_plot_tune.sh CRANEBENCH_BINARY SOURCE_DIR}
py=/usr/bin/python3
tool="$src/tools/plot_tune.py"

if ! "$py" -c 'import matplotlib' >/dev/null 2>&1; then
  echo "SKIP: $py cannot import matplotlib (apt-get install python3-matplotlib)"
  exit 77
fi
[[ -x "$bin" ]] || { echo "FAIL: no cranebench binary at $bin"; exit 1; }

tmp=$(mktemp -d "${TMPDIR:-/tmp}/cranebench_plot_tune.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
status=0
fail() { echo "FAIL: $*"; status=1; }

cat >"$tmp/tune.json" <<'JSON'
{"law": "ngo-hong-smc", "training": ["c3-initial-swing"], "gains": "retuned",
 "set": ["/simulation/duration_s=2"],
 "keys": {"k_smc_N": {"min": 1, "max": 400, "scale": "log", "axes": "tied", "start": 80}},
 "budget": {"evaluations": 12}}
JSON
"$bin" tune "$tmp/tune.json" --jobs 1 -q --out "$tmp/out" >"$tmp/tune.log" 2>&1
rc=$?
[[ $rc -eq 0 ]] || fail "cranebench tune exited $rc: $(tail -5 "$tmp/tune.log")"

is_png() {  # FILE
  [[ -s "$1" ]] || { fail "$1 missing or empty"; return; }
  local magic
  magic=$(head -c 8 "$1" | od -An -tx1 | tr -d ' \n')
  [[ "$magic" == "89504e470d0a1a0a" ]] || fail "$1 is not a PNG (magic $magic)"
}

"$py" "$tool" "$tmp/out" >"$tmp/plot.stdout" 2>"$tmp/plot.stderr"
rc=$?
[[ $rc -eq 0 ]] || fail "plot_tune.py exited $rc: $(cat "$tmp/plot.stderr")"
is_png "$tmp/out/convergence.png"
grep -qxF "$tmp/out/convergence.png" "$tmp/plot.stdout" || fail "the figure's path not printed"

# A torn last line is left out, as the resume does.
mkdir -p "$tmp/torn"
head -c -30 "$tmp/out/tune-log.jsonl" >"$tmp/torn/tune-log.jsonl"
"$py" "$tool" "$tmp/torn" --out "$tmp/torn.png" >/dev/null 2>"$tmp/torn.stderr"
rc=$?
[[ $rc -eq 0 ]] || fail "plot_tune.py on a torn log exited $rc: $(cat "$tmp/torn.stderr")"
is_png "$tmp/torn.png"

# A non-finite objective (written "inf") is drawn around, not a crash.
mkdir -p "$tmp/inf"
"$py" - "$tmp/out/tune-log.jsonl" "$tmp/inf/tune-log.jsonl" <<'PY'
import json, sys
lines = open(sys.argv[1], encoding="utf-8").read().splitlines()
second = json.loads(lines[2])
second["objective_s"] = "inf"
lines[2] = json.dumps(second)
open(sys.argv[2], "w", encoding="utf-8").write("\n".join(lines) + "\n")
PY
"$py" "$tool" "$tmp/inf" --out "$tmp/inf.png" >/dev/null 2>"$tmp/inf.stderr"
rc=$?
[[ $rc -eq 0 ]] || fail "plot_tune.py on an inf objective exited $rc: $(cat "$tmp/inf.stderr")"
is_png "$tmp/inf.png"

# Bad input: exit 2 with the reason.
mkdir -p "$tmp/none" "$tmp/other"
echo '{"runs": []}' >"$tmp/other/tune-log.jsonl"
for case in none other; do
  "$py" "$tool" "$tmp/$case" >/dev/null 2>"$tmp/$case.stderr"
  rc=$?
  [[ $rc -eq 2 ]] || fail "plot_tune.py on $case exited $rc, expected 2"
  grep -q "^plot_tune.py: error: " "$tmp/$case.stderr" || fail "no error line for $case: $(cat "$tmp/$case.stderr")"
done

[[ $status -eq 0 ]] && echo "PASS: plot_tune.py"
exit $status
