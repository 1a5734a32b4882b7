#!/usr/bin/env bash
# The cost of --isolate per run (fork, pipe, the result's bytes, rebuilding it): N short runs
# (0.1 s of c1-waves, ngo-hong-smc on erk; TRACE_EVERY, default 10) on one job, with and without
# --isolate, alternated, REPEAT times; prints the median wall time of each and the difference per
# run. Usage: [TRACE_EVERY=N] scripts/isolation_cost.sh [BUILD_DIR] [N] [REPEAT]
# (docs/performance.md, "Isolation").
set -euo pipefail
build=${1:-build}
n=${2:-40}
trace_every=${TRACE_EVERY:-10}
repeat=${3:-7}
binary=$(cd "$build" && pwd)/cli/cranebench
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# N copies of one short scenario (the file names make the run names).
mkdir "$work/scenarios"
for ((i = 0; i < n; ++i)); do
  echo '{"extends": "c1-waves", "simulation": {"duration_s": 0.1}}' > "$work/scenarios/s$i.json"
done
run() {
  local start end
  start=$(date +%s.%N)
  "$binary" run "$work/scenarios" --controllers ngo-hong-smc --integrator erk --jobs 1 \
    --trace-every "$trace_every" -q --out "$work/out" "$@" > /dev/null
  end=$(date +%s.%N)
  echo "$end - $start" | bc -l
}
median() { sort -g | awk '{a[NR] = $1} END {print a[int((NR + 1) / 2)]}'; }
plain=() isolated=()
for ((r = 0; r < repeat; ++r)); do
  plain+=("$(run)")
  isolated+=("$(run --isolate)")
done
p=$(printf '%s\n' "${plain[@]}" | median)
i=$(printf '%s\n' "${isolated[@]}" | median)
runs=$n
echo "load average: $(cut -d' ' -f1-3 /proc/loadavg)"
printf 'runs %d, trace every %d, jobs 1: in process %.3f s, isolated %.3f s (medians of %d)\n' "$runs" "$trace_every" "$p" "$i" "$repeat"
printf 'isolation cost: %.2f ms per run\n' "$(echo "($i - $p) * 1000 / $runs" | bc -l)"
