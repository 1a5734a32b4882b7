#!/usr/bin/env bash
# The fair comparison (results/FAIR_COMPARISON.md): five laws, each tuned as well as
# `cranebench tune` can under the same limits, then evaluated on scenarios no tune saw.
#   1. tunes (scenarios/tune/fair/{a,b}-<law>.json, --jobs 2), each from every seed of SEEDS (one
#      generated tune file per seed, OUT/tune-files/<study>-<law>-seed<S>.json, extending the
#      shipped one with its seed; OUT/tune-<study>-<law>-seed<S>/): study (a) the shared retuned
#      surface (the laws without one: the law's defaults), each law tuning only its own law terms;
#      study (b) each law tuning all its terms, from the result of its study (a); all on c1-c4 at
#      the 50 N limit with the same objective, chattering limit and budgets. That is round 1; round
#      R > 1 runs the whole search again from the best point so far with seeds 1000 (R - 1) + S
#      (OUT/tune-<study>-<law>-r<R>-seed<S>/), until a round improves the best by less than 0.5 %
#      (at most FAIR_ROUNDS rounds; tools/fair_rounds.py). A tune that already finished in OUT is
#      replayed from its log (seconds). The best over every round and seed is the study's result,
#      copied to RESULTS/fair/<study>-<law>.json (its seeds and the command prepended to its
#      description). Then the bound probes: J of the result with each parameter that lies on a
#      bound that is not a physical limit moved to 8 points past it (OUT/probes/, one evaluation
#      each; listed in OUT/probes-<study>-<law>.txt).
#   2. held-out runs, for the untuned gains (retuned) and every tuned gain set: harsh and rig-harsh
#      (the scenarios' own integrator), the paired Monte-Carlo
#      scenarios/sweeps/fair-held-out-monte-carlo.json (every law: a sweep file extending it with
#      that law and its gains, so every law sees the same draws), and the payload mass x rope
#      length grid of scenarios/sweeps/payload-rope.json (one base per law, each with its gains).
#   3. tools/fair_comparison_report.py: RESULTS/FAIR_COMPARISON.md and its figures.
# Usage: scripts/fair_comparison.sh [BUILD_DIR=build] [OUT_DIR=out/fair]
# Environment:
#   FAIR_SEEDS="1 2 3"  the seeds of round 1 of every tune (default 1 2 3; at least 2 for a spread)
#   FAIR_ROUNDS=4       the most rounds of a search (default 4; 2 for a smoke run)
#   FAIR_LAWS, FAIR_STUDIES, FAIR_TUNES_ONLY=1   part of the tunes alone (default: every law, studies
#                       "a b"), then stop before the held-out runs: e.g. the study (a) results a
#                       study (b) tune file starts from. The report needs every law and study.
#   FAIR_SMOKE=1        a quick check of the whole pipeline, never a result: tiny budgets (24
#                       evaluations, a global stage of 16 with a population of 13), seeds 1 2, at
#                       most 2 rounds, 8 Monte-Carlo draws and a 2 x 2 map; OUT defaults to
#                       out/fair-smoke and the report, gain sets and figures go to OUT/results/,
#                       never to results/.
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build}"
smoke="${FAIR_SMOKE:-0}"
if [ "$smoke" = 1 ]; then
  out="${2:-out/fair-smoke}"
  seeds="${FAIR_SEEDS:-1 2}"
  max_rounds="${FAIR_ROUNDS:-2}"
  results="$out/results"
else
  out="${2:-out/fair}"
  seeds="${FAIR_SEEDS:-1 2 3}"
  max_rounds="${FAIR_ROUNDS:-4}"
  results=results
fi
bin="$build/cli/cranebench"
py=/usr/bin/python3  # Debian's interpreter: it has numpy and matplotlib
laws="${FAIR_LAWS:-proposed-asmc zhu-khayati-asmc ngo-hong-smc lqr shaped-pd}"
studies="${FAIR_STUDIES:-a b}"
law_list=$(echo $laws | tr ' ' ,)
mkdir -p "$out/sweeps" "$out/tune-files" "$results/fair" "$results/figures"
rel() { realpath -m --relative-to="$1" "$2"; }  # rel FROM_DIR PATH: PATH as seen from FROM_DIR
# restart_if_changed DIR FILE...: DIR (a tune's or a sweep's output, which resumes where it stopped
# and refuses other inputs) is emptied when the files it was made from have changed since: a
# retuned gain set, a tune file with other bounds. The files' digest is kept in DIR.inputs; a DIR
# made before it had one is kept (the tool itself refuses it if its inputs differ).
restart_if_changed() {
  local dir=$1 sum
  shift
  sum=$(cat "$@" | sha256sum | cut -d' ' -f1)
  if [ -d "$dir" ] && [ -f "$dir.inputs" ] && [ "$(cat "$dir.inputs")" != "$sum" ]; then
    echo "   $dir: its inputs changed since it was made; starting it over"
    rm -rf "$dir"
  fi
  echo "$sum" > "$dir.inputs"
}
start=$(date +%s)

# run_round STUDY LAW ROUND START_GAINS: one round of the study's search, every seed (round 1 from
# the study's start point, START_GAINS "-" for the shipped file's own; a later round from the
# incumbent of the round before, with new seeds: tools/fair_rounds.py).
run_round() {
  local s=$1 law=$2 r=$3 start_gains=$4 seed rs file dir tag
  for seed in $seeds; do
    rs=$seed tag=""
    if [ "$r" -gt 1 ]; then rs=$(( 1000 * (r - 1) + seed )) tag="-r$r"; fi
    echo "== tune, study $s, $law, round $r, seed $rs"
    file="$out/tune-files/$s-$law$tag-seed$rs.json"
    dir="$out/tune-$s-$law$tag-seed$rs"
    "$py" tools/fair_rounds.py tune-file "$file" "scenarios/tune/fair/$s-$law.json" "$rs" \
      "$start_gains" "$smoke"
    inputs=("$file" scenarios/tune/fair/a-$law.json scenarios/tune/fair/$s-$law.json)
    [ -f "scenarios/tune/$law.json" ] && inputs+=("scenarios/tune/$law.json")
    [ "$start_gains" != - ] && inputs+=("$start_gains")
    restart_if_changed "$dir" "${inputs[@]}"
    "$bin" tune "$file" --jobs 2 --out "$dir" --quiet
    "$py" - "$dir" <<'PY'
import json, os, sys
folder = sys.argv[1]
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
PY
  done
}

for s in $studies; do
  for law in $laws; do
    # Rounds until one improves the incumbent by less than 0.5 % (at most FAIR_ROUNDS); round 1
    # of study (b) starts from the result of study (a).
    start_gains=-
    [ "$s" = b ] && start_gains="$results/fair/a-$law.json"
    r=1
    while :; do
      run_round "$s" "$law" "$r" "$start_gains"
      verdict=$("$py" tools/fair_rounds.py pick "$out" "$s" "$law" "$r" $seeds)
      [ "$verdict" = stop ] && break
      if [ "$r" -ge "$max_rounds" ]; then
        echo "   study $s, $law: round $r still improved the best by 0.5 % or more; FAIR_ROUNDS=$max_rounds reached"
        break
      fi
      start_gains="$out/incumbent-$s-$law-r$r.json"
      r=$(( r + 1 ))
    done
    # The study's result: the best over every round and seed.
    "$py" tools/fair_rounds.py result "$out" "$s" "$law" "$r" "$results/fair/$s-$law.json" \
      "$smoke" $seeds
    # The bound probes: J past each bound the result lies on (one evaluation per point).
    rm -f "$out/probes-$s-$law.txt"
    "$py" tools/fair_rounds.py probes "$out" "$s" "$law" "$r" "scenarios/tune/fair/$s-$law.json" \
      $seeds | while read -r pfile pdir pname pside pvalue; do
      [ -n "$pfile" ] || continue
      mkdir -p "$(dirname "$pdir")"
      restart_if_changed "$pdir" "$pfile" "${pfile%.json}-gains.json"
      # A point the gain set refuses (exit 2: beyond a limit of the law) is listed as refused.
      if "$bin" tune "$pfile" --jobs 2 --out "$pdir" --quiet > /dev/null 2> "$pdir.err"; then
        echo "$pdir $pname $pside $pvalue" >> "$out/probes-$s-$law.txt"
      elif [ $? -eq 2 ]; then
        echo "$pdir $pname $pside $pvalue refused" >> "$out/probes-$s-$law.txt"
      else
        cat "$pdir.err" >&2
        exit 1
      fi
    done
    echo "$r" > "$out/rounds-$s-$law.txt"
  done
done

if [ "${FAIR_TUNES_ONLY:-0}" = 1 ]; then
  echo "FAIR_TUNES_ONLY=1: the tunes of studies ($studies) for $laws are done; no held-out runs, no report"
  exit 0
fi
held_out_start=$(date +%s)
echo "== held-out: harsh and rig-harsh"
"$bin" run harsh rig-harsh --controllers "$law_list" --gains retuned --trace-every 0 --jobs 2 \
  --out "$out/scenarios-untuned" --quiet > /dev/null || [ $? -eq 1 ]
for s in a b; do
  for law in $laws; do
    "$bin" run harsh rig-harsh --controllers "$law" --gains "$results/fair/$s-$law.json" \
      --trace-every 0 --jobs 2 --out "$out/scenarios-$s-$law" --quiet > /dev/null || [ $? -eq 1 ]
  done
done

# The held-out Monte-Carlo and the map as this invocation runs them: the shipped files with the
# five laws (and, for a smoke run, 8 draws and a 2 x 2 grid).
"$py" - "$out/sweeps" "$smoke" "$law_list" <<'PY'
import json, os, sys
folder, smoke, laws = sys.argv[1], sys.argv[2] == "1", sys.argv[3].split(",")
def rel(path):
    return os.path.relpath(os.path.abspath(path), os.path.abspath(folder))
mc = {"extends": rel("scenarios/sweeps/fair-held-out-monte-carlo.json"),
      "base": rel("scenarios/examples/jonswap-ss3.json"),
      "description": "The held-out Monte-Carlo of the fair comparison, every law on the untuned retuned gains.",
      "controllers": laws}
grid = {"extends": rel("scenarios/sweeps/payload-rope.json"), "base": rel("scenarios/c1-waves.json"),
        "description": "The payload mass x rope length grid of the fair comparison, every law on the untuned retuned gains.",
        "controllers": laws}
if smoke:
    with open("scenarios/sweeps/fair-held-out-monte-carlo.json", encoding="utf-8") as f:
        axes = json.load(f)["axes"]
    for a in axes:
        if "random" in a:
            a["random"]["samples"] = 8
        else:
            a["values"] = a["values"][:8]
    mc["axes"] = axes
    mc["description"] += " SMOKE: 8 draws."
    grid["axes"] = [
        {"name": "payload_mass_kg", "pointer": "/plant/payload_mass_kg", "linspace": [0.5, 2.0, 2]},
        {"name": "rope_length_m", "pointer": "/plant/rope_length_m", "linspace": [0.2, 0.5, 2]}]
    grid["description"] += " SMOKE: 2 x 2."
for name, doc in (("mc-base.json", mc), ("map-base.json", grid)):
    text = json.dumps(doc, indent=2) + "\n"
    path = os.path.join(folder, name)
    if not os.path.exists(path) or open(path, encoding="utf-8").read() != text:
        with open(path, "w", encoding="utf-8") as f:
            f.write(text)
PY

echo "== held-out: Monte-Carlo, untuned (retuned)"
"$bin" sweep "$out/sweeps/mc-base.json" --jobs 2 --out "$out/mc-untuned" --quiet \
  > "$out/mc-untuned.txt" || [ $? -eq 1 ]
for s in a b; do
  for law in $laws; do
    echo "== held-out: Monte-Carlo, study $s, $law"
    cat > "$out/sweeps/mc-$s-$law.json" <<JSON
{
  "extends": "mc-base.json",
  "description": "The held-out Monte-Carlo of the fair comparison for $law with its study ($s) gains: the same seed and points as mc-base.json.",
  "controllers": ["$law"],
  "gains": "$(rel "$out/sweeps" "$results/fair/$s-$law.json")"
}
JSON
    restart_if_changed "$out/mc-$s-$law" "$out/sweeps/mc-$s-$law.json" "$out/sweeps/mc-base.json" \
      "$results/fair/$s-$law.json"
    "$bin" sweep "$out/sweeps/mc-$s-$law.json" --jobs 2 --out "$out/mc-$s-$law" --quiet \
      > "$out/mc-$s-$law.txt" || [ $? -eq 1 ]
  done
done

echo "== robustness maps: payload mass x rope length"
"$bin" sweep "$out/sweeps/map-base.json" --jobs 2 --out "$out/map-untuned" --quiet \
  > /dev/null || [ $? -eq 1 ]
for s in a b; do
  bases=""
  for law in $laws; do
    cat > "$out/sweeps/$s-$law.json" <<JSON
{
  "extends": "$(rel "$out/sweeps" scenarios/c1-waves.json)",
  "description": "c1-waves with $law on its study ($s) gains, for the robustness map of the fair comparison.",
  "controllers": ["$law"],
  "gains": "$(rel "$out/sweeps" "$results/fair/$s-$law.json")"
}
JSON
    bases="$bases${bases:+, }\"$s-$law.json\""
  done
  cat > "$out/sweeps/map-$s.json" <<JSON
{
  "extends": "map-base.json",
  "description": "The payload mass x rope length grid of map-base.json, each law on its study ($s) gains (one base per law).",
  "base": [$bases],
  "gains": null,
  "controllers": null
}
JSON
  gain_files=()
  for law in $laws; do gain_files+=("$out/sweeps/$s-$law.json" "$results/fair/$s-$law.json"); done
  restart_if_changed "$out/map-$s" "$out/sweeps/map-$s.json" "$out/sweeps/map-base.json" \
    "${gain_files[@]}"
  "$bin" sweep "$out/sweeps/map-$s.json" --jobs 2 --out "$out/map-$s" --quiet > /dev/null || [ $? -eq 1 ]
done

echo "== report ($results/FAIR_COMPARISON.md)"
smoke_flag=()
[ "$smoke" = 1 ] && smoke_flag=(--smoke)
"$py" tools/fair_comparison_report.py "$out" --cranebench "$bin" --laws "$law_list" \
  --seeds "$(echo $seeds | tr ' ' ,)" --max-rounds "$max_rounds" --gains-dir "$results/fair" \
  "${smoke_flag[@]}" \
  --out "$results/FAIR_COMPARISON.md" --figures-dir "$results/figures" \
  --wall-time-s "$(( $(date +%s) - start ))" --held-out-wall-time-s "$(( $(date +%s) - held_out_start ))"
echo "wrote $results/FAIR_COMPARISON.md, $results/fair/ and $results/figures/fair_*.png"
