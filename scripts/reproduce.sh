#!/usr/bin/env bash
# The paper reproduction: runs the shipped matrix (5 scenarios x the paper's 3 controllers and the
# 2 shipped baselines lqr and shaped-pd, 100 s) for each gain set (paper, paper-saturated, retuned), full-rate traces of `harsh` for the figures, the
# sliding-dynamics analysis, the rig effects on rig-harsh (scripts/rig_effects.sh), then regenerates
# results/figures/*.png, results/RIG_EFFECTS.md and results/REPORT.md with the scripts in tools/
# (they read the outputs through python/cranebench_results and ask the binary for the resolved
# scenarios).
# Usage: scripts/reproduce.sh [BUILD_DIR=build] [OUT_DIR=out]
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build}"
out="${2:-out}"
bin="$build/cli/cranebench"
py=/usr/bin/python3  # Debian's interpreter: it has numpy, matplotlib and h5py
# The paper's three laws, then the industrial baselines shipped with cranebench (laws/: extra rows
# of REPORT.md, marked as not part of the paper).
laws=proposed-asmc,zhu-khayati-asmc,ngo-hong-smc,lqr,shaped-pd
mkdir -p "$out" results/figures
for gains in paper paper-saturated retuned; do
  echo "== matrix, gains $gains"
  mkdir -p "$out/$gains"
  # Exit code 1 (a run failed) is expected for the literal paper gains: failures are data.
  "$bin" run --gains "$gains" --controllers "$laws" --trace-every 0 --out "$out/$gains" --quiet \
    | tee "$out/$gains/table.txt" || [ $? -eq 1 ]
  echo "== harsh full-rate traces, gains $gains"
  "$bin" run harsh --gains "$gains" --trace-every 1 --out "$out/$gains-harsh" --quiet > "$out/$gains-harsh.txt" || [ $? -eq 1 ]
  "$py" tools/plot_figures.py "$out/$gains-harsh/traces.h5" --scenario harsh --tag "$gains" \
    --out-dir results/figures
done
for gains in paper retuned; do
  "$bin" analyze --gains "$gains" --rope-length 0.32 --rope-length 0.2 --json > "$out/analysis-$gains.json"
done
echo "== rig effects (results/RIG_EFFECTS.md)"
bash scripts/rig_effects.sh "$build" "$out/rig-effects"
"$py" tools/make_report.py --cranebench "$bin" --out results/REPORT.md --rig results/RIG_EFFECTS.md \
  --metrics paper="$out/paper/metrics.json" \
  --metrics paper-saturated="$out/paper-saturated/metrics.json" \
  --metrics retuned="$out/retuned/metrics.json" \
  --analysis paper="$out/analysis-paper.json" --analysis retuned="$out/analysis-retuned.json"
echo "wrote results/REPORT.md and results/figures/"
