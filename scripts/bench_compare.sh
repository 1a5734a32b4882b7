#!/usr/bin/env bash
# Compares the Google Benchmark results of two revisions with Google Benchmark's compare.py
# (Debian package libbenchmark-tools; scripts/setup.sh installs it and python3-scipy, which its
# Mann-Whitney U test needs).
#
#   scripts/bench_compare.sh REV_A REV_B [benchmark args...]
#   scripts/bench_compare.sh HEAD~1 HEAD --benchmark_filter='BM_ControllerStep|BM_PlantRhs'
#
# Each revision is exported with `git archive` (committed content only: uncommitted changes are not
# compared) into $BENCH_COMPARE_DIR/<full commit hash>/src and built Release in .../build, only the
# cranebench_bench target. Both are kept, so a second comparison of the same commits only reruns.
# Each binary then runs once, A before B, with
#   --benchmark_repetitions=$BENCH_REPETITIONS --benchmark_out=<dir>/<A|B>.json
#   --benchmark_out_format=json  [benchmark args...]
# (arguments given later win, so --benchmark_repetitions in the arguments overrides the default),
# and compare.py prints the table for the two JSON files (by default only the aggregates and the U
# test, `-a`; every repetition is still used for the test). `uptime` is printed before each run:
# the machine is shared, and a change of load between the two runs shows up as a change of time.
#
# Environment: BENCH_COMPARE_DIR (default ${TMPDIR:-/tmp}/cranebench-bench-compare),
# BENCH_REPETITIONS (default 10: compare.py's U test wants at least 9), BENCH_COMPARE_JOBS (build
# jobs, default nproc), BENCH_COMPARE_PY_ARGS (compare.py options, default "-a"; "" shows every
# repetition; --no-color is added when stdout is not a terminal). Exit status: 0 compared, 1 a build or a run failed, 2 bad usage or a
# missing tool.
set -euo pipefail

usage() {
  sed -n '2,8p' "$0" | sed 's/^# \{0,1\}//' >&2
  exit 2
}
# die MESSAGE [EXIT_STATUS]: 2 (bad usage, missing tool) unless told otherwise.
die() {
  echo "bench_compare: error: $1" >&2
  exit "${2:-2}"
}

[ $# -ge 2 ] || usage
rev_a=$1
rev_b=$2
shift 2

repo=$(git -C "$(dirname "$0")/.." rev-parse --show-toplevel)
resolve() {
  local sha
  if ! sha=$(git -C "$repo" rev-parse --verify --quiet "$1^{commit}"); then
    die "'$1' is not a commit of $repo (try a branch, a tag, a hash or HEAD~N)"
  fi
  echo "$sha"
}
sha_a=$(resolve "$rev_a")
sha_b=$(resolve "$rev_b")

# compare.py and its imports (gbench, scipy, numpy) are Debian's: run it with Debian's python3, not
# whatever python3 comes first on PATH (a pyenv one here, without Debian's packages).
python=/usr/bin/python3
compare_py=/usr/share/benchmark/compare.py
[ -x "$python" ] || die "$python not found (Debian package python3; run scripts/setup.sh)"
[ -f "$compare_py" ] || die "$compare_py not found (Debian package libbenchmark-tools; run scripts/setup.sh)"
"$python" -c 'import scipy.stats, numpy' 2>/dev/null ||
  die "$python cannot import scipy (Debian package python3-scipy; run scripts/setup.sh)"

work=${BENCH_COMPARE_DIR:-${TMPDIR:-/tmp}/cranebench-bench-compare}
reps=${BENCH_REPETITIONS:-10}
jobs=${BENCH_COMPARE_JOBS:-$(nproc)}
[[ $reps =~ ^[1-9][0-9]*$ ]] || die "BENCH_REPETITIONS must be a positive integer, got '$reps'"
mkdir -p "$work"

# Exports and builds one commit; prints the benchmark binary's path.
build_rev() {
  local sha=$1 dir="$work/$1"
  if [ ! -f "$dir/exported" ]; then
    rm -rf "$dir/src"
    mkdir -p "$dir/src"
    git -C "$repo" archive --format=tar "$sha" | tar -x -C "$dir/src" ||
      die "cannot export $sha into $dir/src" 1
    touch "$dir/exported"  # only a complete export is reused
  fi
  [ -f "$dir/src/bench/CMakeLists.txt" ] || die "commit $sha has no bench/ (no cranebench_bench target)"
  local generator=()
  command -v ninja >/dev/null 2>&1 && generator=(-G Ninja)
  echo "bench_compare: building ${sha:0:12} in $dir/build (log: $dir/build.log)" >&2
  if ! { cmake -S "$dir/src" -B "$dir/build" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release \
           -DCRANEBENCH_BUILD_TESTS=OFF &&
         cmake --build "$dir/build" --target cranebench_bench --parallel "$jobs"; } \
       >"$dir/build.log" 2>&1; then
    tail -n 30 "$dir/build.log" >&2
    die "build of ${sha:0:12} failed (full log: $dir/build.log)" 1
  fi
  [ -x "$dir/build/bench/cranebench_bench" ] || die "build of ${sha:0:12} made no bench/cranebench_bench" 1
  echo "$dir/build/bench/cranebench_bench"
}

bin_a=$(build_rev "$sha_a")
bin_b=$(build_rev "$sha_b")

out="$work/compare-${sha_a:0:12}-${sha_b:0:12}-$(date -u +%Y%m%dT%H%M%SZ)"
mkdir -p "$out"
run_rev() {
  local label=$1 bin=$2 sha=$3
  echo "bench_compare: $label = ${sha:0:12}: $(uptime)" >&2
  if ! "$bin" --benchmark_repetitions="$reps" --benchmark_out="$out/$label.json" \
       --benchmark_out_format=json "${@:4}" >"$out/$label.console.txt" 2>&1; then
    tail -n 20 "$out/$label.console.txt" >&2
    die "benchmark run of $label (${sha:0:12}) failed (output: $out/$label.console.txt)" 1
  fi
  # A filter that matches nothing makes the binary exit 0 without writing results.
  [ -s "$out/$label.json" ] || die "the run of $label wrote no results (does the filter match?)" 1
}
run_rev A "$bin_a" "$sha_a" "$@"
run_rev B "$bin_b" "$sha_b" "$@"
echo "bench_compare: done: $(uptime)" >&2

echo "A = $rev_a (${sha_a:0:12}), B = $rev_b (${sha_b:0:12}), $reps repetitions; outputs in $out"
read -r -a compare_args <<<"${BENCH_COMPARE_PY_ARGS--a}"
[ -t 1 ] || compare_args+=(--no-color)
"$python" "$compare_py" "${compare_args[@]}" benchmarks "$out/A.json" "$out/B.json"
