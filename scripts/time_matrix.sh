#!/usr/bin/env bash
# Times the shipped matrix (5 scenarios x 3 controllers, 100 s each) with --jobs 1 and --jobs 2 and
# prints wall time, mean per-run time, speedup and peak memory (docs/design.md#performance-goals goals: <= 0.25 s per run
# on one core, <= 3 s for the matrix on 2 jobs, speedup >= 1.8), and where the output time goes
# (CRANEBENCH_OUTPUT_TIMING: trace encoding CPU per run on the workers, the serialized writer's time
# per run, the commit, the trace file's size). The load average is printed with every timing: on a
# shared machine a speedup measured at a load above the core count means little.
# REPEAT=N runs each job count N times, alternating, and keeps the fastest (default 1).
# Extra arguments go to `cranebench run`, e.g.  scripts/time_matrix.sh --set /simulation/integrator/method=rk4
# Usage: [REPEAT=N] scripts/time_matrix.sh [BUILD_DIR=build] [-- extra run args]
set -euo pipefail
cd "$(dirname "$0")/.."
build=build
if [ $# -gt 0 ] && [ "$1" != "--" ] && [ "${1#-}" = "$1" ]; then build=$1; shift; fi
[ "${1:-}" = "--" ] && shift
bin="$build/cli/cranebench"
[ -x "$bin" ] || { echo "no $bin: build first (scripts/build.sh $build)" >&2; exit 2; }
repeat=${REPEAT:-1}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
load() { cut -d' ' -f1-3 /proc/loadavg; }
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//')"
declare -A wall
for ((k = 1; k <= repeat; k++)); do
  for jobs in 1 2; do
    before=$(load)
    CRANEBENCH_OUTPUT_TIMING=1 /usr/bin/time -f "%e %M" -o "$tmp/time$jobs" "$bin" run --jobs "$jobs" \
      --quiet --trace-every 10 --out "$tmp/out$jobs" "$@" > "$tmp/table$jobs" 2> "$tmp/err$jobs" || true
    read -r w rss < "$tmp/time$jobs"
    if [ -z "${wall[$jobs]:-}" ] || /usr/bin/python3 -c "import sys; sys.exit(not $w < ${wall[$jobs]})"; then
      wall[$jobs]=$w
    fi
    per_run=$(/usr/bin/python3 -c "
import json; r = json.load(open('$tmp/out$jobs/metrics.json'))['runs']
print(f\"{sum(x['timing']['wall_time_s'] for x in r) / len(r):.3f} s mean, {max(x['timing']['wall_time_s'] for x in r):.3f} s max over {len(r)} runs\")")
    echo "jobs $jobs: wall ${w} s, per run ${per_run}, peak RSS $((rss / 1024)) MiB (load before: $before, after: $(load))"
    sed -n 's/^cranebench: output timing: /  output: /p' "$tmp/err$jobs"
  done
done
if [ "$repeat" -gt 1 ]; then echo "fastest of $repeat: jobs 1 ${wall[1]} s, jobs 2 ${wall[2]} s"; fi
/usr/bin/python3 -c "print(f'speedup jobs 2 vs 1: {${wall[1]} / ${wall[2]}:.2f}x')"
