#!/usr/bin/env bash
# Rig effects on the harsh conditions (results/RIG_EFFECTS.md): scenarios/rig-harsh.json for the
# three laws with the paper-saturated gains, each rig effect alone, a sweep of the swing damping,
# the actuator effects left out of rig-harsh (one sample of delay, a slew-rate limit), and the
# retuned gains on the rig; then writes results/RIG_EFFECTS.md (tools/rig_effects_report.py).
# Each variant's folder OUT/NAME holds its metrics.json and resolved.json (`cranebench validate
# --print-resolved` with the run's own --set arguments): the report's only inputs.
# Usage: scripts/rig_effects.sh [BUILD_DIR=build] [OUT_DIR=out/rig-effects]
#                               [REPORT=results/RIG_EFFECTS.md] [--set /pointer=value ...]
# The --set arguments after REPORT apply to every variant (tests/tools/test_reports.sh runs short
# variants on the fast path this way); paths are relative to the repository root.
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build}"
out="${2:-out/rig-effects}"
report="${3:-results/RIG_EFFECTS.md}"
shift $(( $# < 3 ? $# : 3 ))
every=("$@")
bin="$build/cli/cranebench"
mkdir -p "$out"

run() {  # NAME SCENARIO [--set /pointer=value ...]
  local name="$1" scenario="$2"
  shift 2
  echo "== $name" >&2
  mkdir -p "$out/$name"
  # The scenario and gain set as this run sees them (extends and the --set applied), for the
  # report: it reads every value it quotes from here, never from the files themselves.
  "$bin" validate "$scenario" --print-resolved "$@" ${every[@]+"${every[@]}"} \
    > "$out/$name/resolved.json"
  # Exit code 1 (a run failed) is data here, not an error.
  "$bin" run "$scenario" --trace-every 0 --out "$out/$name" --quiet "$@" \
    ${every[@]+"${every[@]}"} > "$out/$name.txt" || [ $? -eq 1 ]
}

no_friction=(--set /plant/trolley_viscous_friction_Nspm=0 --set /plant/trolley_coulomb_friction_N=0)
run rigid scenarios/harsh.json
run rig scenarios/rig-harsh.json
run friction-only scenarios/rig-harsh.json --set /sensors=null --set /plant/swing_damping_Nmsprad=0
run damping-only scenarios/rig-harsh.json --set /sensors=null "${no_friction[@]}"
run sensors-only scenarios/rig-harsh.json --set /plant/swing_damping_Nmsprad=0 "${no_friction[@]}"
# The sensors one group at a time (the values of rig-harsh.json).
rigid_plant=(--set /plant/swing_damping_Nmsprad=0 "${no_friction[@]}")
run sensors-trolley scenarios/rig-harsh.json "${rigid_plant[@]}" \
  --set '/sensors={"quantization":{"x_m":2.5e-5,"y_m":2.5e-5},"noise_std":{"x_m":5e-6,"y_m":5e-6}}'
run sensors-angles scenarios/rig-harsh.json "${rigid_plant[@]}" \
  --set '/sensors={"quantization":{"delta_rad":1.534e-3,"theta_rad":1.534e-3},"noise_std":{"delta_rad":2e-4,"theta_rad":2e-4}}'
run sensors-ship scenarios/rig-harsh.json "${rigid_plant[@]}" --set '/sensors={"ship_noise_std_rad":5e-4}'
for c in 0.008 0.02 0.05 0.12; do
  run "damping-$c" scenarios/rig-harsh.json --set /plant/swing_damping_Nmsprad=$c
done
run rigid-delay-1 scenarios/harsh.json --set '/gain_overrides={"delay_samples":1}'
run rig-delay-1 scenarios/rig-harsh.json --set '/gain_overrides={"delay_samples":1}'
for r in 1000 5000 20000; do
  run "rig-rate-$r" scenarios/rig-harsh.json --set "/actuator={\"rate_limit_N_per_s\":$r}"
done
# The slowest slew limit again on the reference integrator: whether the SMC survives it is decided
# by integration-error-sized perturbations (docs/performance.md, "Where the bar does not reach").
run reference-rate-1000 scenarios/rig-harsh.json --set '/actuator={"rate_limit_N_per_s":1000}' \
  --integrator reference
run rig-retuned scenarios/rig-harsh.json --set /gains=retuned
run rigid-retuned scenarios/harsh.json --set /gains=retuned

/usr/bin/python3 tools/rig_effects_report.py "$out" --out-file "$report"
