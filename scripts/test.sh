#!/usr/bin/env bash
# The whole test suite: set up, build (Release), run every CTest/GoogleTest test; then the same
# suite under AddressSanitizer + UndefinedBehaviorSanitizer (skip with CRANEBENCH_SKIP_SANITIZERS=1);
# then a one-minute libFuzzer pass over the input readers (skip with CRANEBENCH_SKIP_FUZZ=1).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh build
ctest --test-dir build --output-on-failure --parallel "$(nproc)"
if [ "${CRANEBENCH_SKIP_SANITIZERS:-0}" != "1" ]; then
  # -g1: line tables for the sanitizers' stack traces, without full debug info (compile time).
  bash scripts/build.sh build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCRANEBENCH_SANITIZE=ON \
    -DCRANEBENCH_BUILD_BENCH=OFF "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O2 -g1 -DNDEBUG"
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir build-asan --output-on-failure --parallel "$(nproc)"
fi
if [ "${CRANEBENCH_SKIP_SANITIZERS:-0}" != "1" ]; then
  # ThreadSanitizer over the parallel runner: the worker-pool tests, the batch fault tests (isolation,
  # in-flight window, jobs 2), the sweep runner's tests
  # (parallel points, cancellation, resume, shards), a full --jobs 2 batch (5 scenarios x 3
  # controllers, 1 s each) and a --jobs 2 sweep through the real binary, and a --jobs 2 batch
  # interrupted by SIGINT (exit 130; a TSan report would exit 66).
  generator=()
  command -v ninja >/dev/null 2>&1 && generator=(-G Ninja)
  cmake -S . -B build-tsan "${generator[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCRANEBENCH_TSAN=ON \
    -DCRANEBENCH_BUILD_BENCH=OFF "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O2 -g1 -DNDEBUG"
  cmake --build build-tsan --parallel "$(nproc)" --target test_core test_harness cranebench
  export TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1
  ./build-tsan/tests/test_core --gtest_filter='RunOrdered*'
  ./build-tsan/tests/test_harness --gtest_filter='SweepRun*:BatchFaults*'
  tsan_out=$(mktemp -d)
  ./build-tsan/cli/cranebench run --jobs 2 --set /simulation/duration_s=1 --quiet --out "$tsan_out/run" > /dev/null
  printf '%s\n' "{ \"base\": \"$PWD/scenarios/c4-impact.json\", \"gains\": \"retuned\"," \
    '  "set": ["/simulation/duration_s=0.5"],' \
    '  "axes": [{ "name": "m", "pointer": "/plant/payload_mass_kg", "values": [0.5, 1, 1.5, 2] }] }' \
    > "$tsan_out/sweep.json"
  ./build-tsan/cli/cranebench sweep "$tsan_out/sweep.json" --jobs 2 --quiet --out "$tsan_out/sweep" > /dev/null
  ./build-tsan/cli/cranebench run --jobs 2 --set /simulation/duration_s=100 --quiet \
    --out "$tsan_out/interrupted" > /dev/null &
  pid=$!
  sleep 3
  kill -INT "$pid"
  rc=0
  wait "$pid" || rc=$?
  if [ "$rc" -ne 130 ]; then
    echo "ThreadSanitizer: the interrupted batch exited $rc, expected 130" >&2
    exit 1
  fi
  rm -rf "$tsan_out"
  echo "ThreadSanitizer: worker pool, sweep runner, --jobs 2 batch and sweep, interrupted batch clean"
fi
if [ "${CRANEBENCH_SKIP_FUZZ:-0}" != "1" ]; then
  # libFuzzer over every reader of user files (tests/fuzz/README.md): 60 s over the five targets,
  # seed 1; a crash, unexpected exception, sanitizer report, leak or timeout fails the run.
  FUZZ_SEED=1 bash scripts/fuzz.sh 60
fi
