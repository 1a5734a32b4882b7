#!/usr/bin/env bash
# The fair comparison (results/FAIR_COMPARISON.md): each law tuned as well as `cranebench tune`
# can under the same limits, then evaluated on scenarios no tune saw.
#   1. six tunes (scenarios/tune/fair/{a,b}-<law>.json, --jobs 2): study (a) the shared retuned
#      surface, each law tuning only its own law terms; study (b) each law tuning its surface too;
#      all on c1-c4 at the 50 N limit with the same objective and chattering limit. A tune that
#      already finished in OUT is replayed from its log (seconds). The best gain sets are copied
#      to results/fair/<study>-<law>.json (the command
#      prepended to their descriptions).
#   2. held-out runs, for the untuned gains (retuned) and every tuned gain set: harsh and rig-harsh
#      (the scenarios' own integrator), the paired Monte-Carlo
#      scenarios/sweeps/fair-held-out-monte-carlo.json (a tuned gain set: a sweep file extending it
#      with that law and its gains, so every law sees the same draws), and the payload mass x rope
#      length grid of scenarios/sweeps/payload-rope.json (one base per law, each with its gains).
#   3. tools/fair_comparison_report.py: results/FAIR_COMPARISON.md and its figures.
# Usage: scripts/fair_comparison.sh [BUILD_DIR=build] [OUT_DIR=out/fair]
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build}"
out="${2:-out/fair}"
bin="$build/cli/cranebench"
py=/usr/bin/python3  # Debian's interpreter: it has numpy and matplotlib
laws="proposed-asmc zhu-khayati-asmc ngo-hong-smc"
mkdir -p "$out/sweeps" results/fair results/figures
rel() { realpath --relative-to="$out/sweeps" "$1"; }  # a path as seen from the generated files
start=$(date +%s)

for s in a b; do
  for law in $laws; do
    echo "== tune, study $s, $law"
    "$bin" tune "scenarios/tune/fair/$s-$law.json" --jobs 2 --out "$out/tune-$s-$law" --quiet
    "$py" - "$out/tune-$s-$law" "results/fair/$s-$law.json" "$s" "$law" <<'PY'
import json, os, sys
folder, target, study, law = sys.argv[1:]
# timing.json: the wall time of the invocations that simulated evaluations of this tune (a
# replayed tune's tune.json holds the replay's).
with open(os.path.join(folder, "tune.json"), encoding="utf-8") as f:
    timing = json.load(f)["timing"]
path = os.path.join(folder, "timing.json")
total = {"wall_time_s": 0.0, "evaluations_simulated": 0}
if os.path.exists(path):
    with open(path, encoding="utf-8") as f:
        total = json.load(f)
if timing["evaluations_simulated"]:
    total["wall_time_s"] += timing["wall_time_s"]
    total["evaluations_simulated"] += timing["evaluations_simulated"]
    with open(path, "w", encoding="utf-8") as f:
        json.dump(total, f)
with open(os.path.join(folder, "best-gains.json"), encoding="utf-8") as f:
    gains = json.load(f)
gains["description"] = (f"Fair comparison, study ({study}), {law}: made by `bash "
                        f"scripts/fair_comparison.sh` (`cranebench tune "
                        f"scenarios/tune/fair/{study}-{law}.json --jobs 2`). " + gains["description"])
with open(target, "w", encoding="utf-8") as f:
    json.dump(gains, f, indent=2, ensure_ascii=False)
    f.write("\n")
PY
  done
done

held_out_start=$(date +%s)
echo "== held-out: harsh and rig-harsh"
"$bin" run harsh rig-harsh --gains retuned --trace-every 0 --jobs 2 --out "$out/scenarios-untuned" \
  --quiet > /dev/null || [ $? -eq 1 ]
for s in a b; do
  for law in $laws; do
    "$bin" run harsh rig-harsh --controllers "$law" --gains "results/fair/$s-$law.json" \
      --trace-every 0 --jobs 2 --out "$out/scenarios-$s-$law" --quiet > /dev/null || [ $? -eq 1 ]
  done
done

echo "== held-out: Monte-Carlo, untuned (retuned)"
mc=scenarios/sweeps/fair-held-out-monte-carlo.json
"$bin" sweep "$mc" --jobs 2 --out "$out/mc-untuned" --quiet > "$out/mc-untuned.txt" || [ $? -eq 1 ]
for s in a b; do
  for law in $laws; do
    echo "== held-out: Monte-Carlo, study $s, $law"
    cat > "$out/sweeps/mc-$s-$law.json" <<JSON
{
  "extends": "$(rel "$mc")",
  "base": "$(rel scenarios/examples/jonswap-ss3.json)",
  "description": "The held-out Monte-Carlo of the fair comparison for $law with its study ($s) gains: the same seed and points as $(basename "$mc").",
  "controllers": ["$law"],
  "gains": "$(rel "results/fair/$s-$law.json")"
}
JSON
    "$bin" sweep "$out/sweeps/mc-$s-$law.json" --jobs 2 --out "$out/mc-$s-$law" --quiet \
      > "$out/mc-$s-$law.txt" || [ $? -eq 1 ]
  done
done

echo "== robustness maps: payload mass x rope length"
"$bin" sweep scenarios/sweeps/payload-rope.json --jobs 2 --out "$out/map-untuned" --quiet \
  > /dev/null || [ $? -eq 1 ]
for s in a b; do
  bases=""
  for law in $laws; do
    cat > "$out/sweeps/$s-$law.json" <<JSON
{
  "extends": "$(rel scenarios/c1-waves.json)",
  "description": "c1-waves with $law on its study ($s) gains, for the robustness map of the fair comparison.",
  "controllers": ["$law"],
  "gains": "$(rel "results/fair/$s-$law.json")"
}
JSON
    bases="$bases${bases:+, }\"$s-$law.json\""
  done
  cat > "$out/sweeps/map-$s.json" <<JSON
{
  "extends": "$(rel scenarios/sweeps/payload-rope.json)",
  "description": "The payload mass x rope length grid of payload-rope.json, each law on its study ($s) gains (one base per law).",
  "base": [$bases],
  "gains": null,
  "controllers": null
}
JSON
  "$bin" sweep "$out/sweeps/map-$s.json" --jobs 2 --out "$out/map-$s" --quiet > /dev/null || [ $? -eq 1 ]
done

echo "== report (results/FAIR_COMPARISON.md)"
"$py" tools/fair_comparison_report.py "$out" --cranebench "$bin" \
  --out results/FAIR_COMPARISON.md --figures-dir results/figures \
  --wall-time-s "$(( $(date +%s) - start ))" --held-out-wall-time-s "$(( $(date +%s) - held_out_start ))"
echo "wrote results/FAIR_COMPARISON.md, results/fair/ and results/figures/fair_*.png"
