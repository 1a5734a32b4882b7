#!/usr/bin/env bash
# End-to-end test of the report generators on SHORT outputs of the real binary (20 s on the fast
# path): scripts/rig_effects.sh (-> tools/rig_effects_report.py) and tools/make_report.py, as
# scripts/reproduce.sh calls them, with the --set of the short runs passed along.
#   test_reports.sh CRANEBENCH_BINARY SOURCE_DIR
# Builds nothing. Exit 0 pass, 1 fail, 77 skip (Debian's /usr/bin/python3 lacks numpy/h5py).
set -u

bin=${1:?usage: test_reports.sh CRANEBENCH_BINARY SOURCE_DIR}
src=${2:?usage: test_reports.sh CRANEBENCH_BINARY SOURCE_DIR}
py=/usr/bin/python3

if ! "$py" -c 'import numpy, h5py' >/dev/null 2>&1; then
  echo "SKIP: $py cannot import numpy and h5py (apt-get install python3-numpy python3-h5py)"
  exit 77
fi
[[ -x "$bin" ]] || { echo "FAIL: no cranebench binary at $bin"; exit 1; }
bin=$(cd "$(dirname "$bin")" && pwd)/$(basename "$bin")
build=$(cd "$(dirname "$bin")/.." && pwd)  # scripts/rig_effects.sh takes BUILD_DIR
[[ "$build/cli/cranebench" -ef "$bin" ]] || { echo "FAIL: $bin is not BUILD_DIR/cli/cranebench"; exit 1; }

tmp=$(mktemp -d "${TMPDIR:-/tmp}/cranebench_reports.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
status=0
fail() { echo "FAIL: $*"; status=1; }

fast=(--set /simulation/duration_s=20 --set '/simulation/integrator={"method":"erk","relative_tolerance":1e-6,"absolute_tolerance":1e-8}')

# 1. The rig effects (the impact moved into the 20 s), through the script reproduce.sh calls.
bash "$src/scripts/rig_effects.sh" "$build" "$tmp/rig" "$tmp/RIG_EFFECTS.md" "${fast[@]}" \
  --set /disturbances/payload_pulses/0/start_s=10 >"$tmp/rig.log" 2>&1 ||
  fail "scripts/rig_effects.sh exited $?: $(tail -5 "$tmp/rig.log")"

# 2. The matrix for the three gain sets and the analyses, then the report.
for gains in paper paper-saturated retuned; do
  "$bin" run --gains "$gains" --trace-every 0 --out "$tmp/$gains" --quiet "${fast[@]}" \
    >"$tmp/$gains.log" 2>&1
  rc=$?
  [[ $rc -eq 0 || $rc -eq 1 ]] || fail "cranebench run --gains $gains exited $rc"
done
for gains in paper retuned; do
  "$bin" analyze --gains "$gains" --rope-length 0.32 --rope-length 0.2 --json \
    >"$tmp/analysis-$gains.json" || fail "cranebench analyze --gains $gains exited $?"
done
"$py" "$src/tools/make_report.py" --cranebench "$bin" --out "$tmp/REPORT.md" \
  --rig "$tmp/RIG_EFFECTS.md" "${fast[@]}" \
  --metrics paper="$tmp/paper/metrics.json" \
  --metrics paper-saturated="$tmp/paper-saturated/metrics.json" \
  --metrics retuned="$tmp/retuned/metrics.json" \
  --analysis paper="$tmp/analysis-paper.json" --analysis retuned="$tmp/analysis-retuned.json" \
  2>"$tmp/report.err" || fail "make_report.py exited $?: $(cat "$tmp/report.err")"

# 3. The reports: no placeholder left, the values of these runs (not of the shipped 100 s CVODE
#    scenarios): the reports take them from the binary's resolved documents and the metrics.
for f in "$tmp/RIG_EFFECTS.md" "$tmp/REPORT.md"; do
  [[ -s "$f" ]] || { fail "$f missing or empty"; continue; }
  ! grep -n '\$' "$f" | head -3 | grep . || fail "$(basename "$f"): a template placeholder is left"
done
expect() {  # FILE TEXT
  grep -qF -- "$2" "$1" || fail "$(basename "$1") lacks: $2"
}
expect "$tmp/RIG_EFFECTS.md" '20 s, 1 kHz, `erk` rtol 1e-6; windows'
expect "$tmp/RIG_EFFECTS.md" 'start at 0 and at the 10 s impact'
expect "$tmp/RIG_EFFECTS.md" '| c_s = 0.008 | proposed-asmc |'
expect "$tmp/RIG_EFFECTS.md" '| rig-harsh + 20 kN/s slew limit | ngo-hong-smc |'
expect "$tmp/RIG_EFFECTS.md" '`tools/rig_effects_report.py`'
expect "$tmp/REPORT.md" '(20 s each, 1 kHz controller, `erk` rtol 1e-6)'
expect "$tmp/REPORT.md" '- **Integration**: `erk`, rtol 1e-6, atol 1e-8, stop at every sample'
expect "$tmp/REPORT.md" 'in about 6 s, the Ngo–Hong SMC in about 16 s'
expect "$tmp/REPORT.md" '## Rig effects: how much of the paper'
expect "$tmp/REPORT.md" 'true m_p = 1.4 kg, l = 0.2 m; the controllers keep 0.73 kg, 0.32 m'
expect "$tmp/REPORT.md" 'For `paper` the figures show the two ASMC failures at t = 0'
# Every run of the matrix is a row of its table, with the metrics of its metrics.json.
PYTHONPATH="$src/python" "$py" - "$tmp" >"$tmp/rows.log" 2>&1 <<'EOF' || fail "$(cat "$tmp/rows.log")"
import sys
from cranebench_results import read_metrics
tmp = sys.argv[1]
text = open(f"{tmp}/REPORT.md", encoding="utf-8").read()
for gains in ("paper", "paper-saturated", "retuned"):
    section = text.split(f"## Results: gain set `{gains}`")[1].split("\n## ")[0]
    for r in read_metrics(f"{tmp}/{gains}/metrics.json"):
        row = f"| {r['scenario']} | {r['controller']} | "
        assert row in section, f"{gains}: no row {row}"
        if r["status"] == "ok":
            peak = f"{r['metrics']['w0.peak_swing_rad']:.3f}"
            line = next(l for l in section.splitlines() if l.startswith(row))
            assert f"| {peak} |" in line, f"{gains}: {row} lacks the peak swing {peak}: {line}"
EOF

# 4. Nothing in Python resolves `extends` any more: the binary does (validate --print-resolved).
if grep -nE 'merge_patch|pop\("extends"|\["extends"\]' "$src"/tools/*.py; then
  fail "a script in tools/ resolves extends itself"
fi

[[ $status -eq 0 ]] && echo "PASS: the report generators on short outputs (RIG_EFFECTS.md, REPORT.md)"
exit $status
