#!/usr/bin/env bash
# Regenerates results/baseline.json, the CI regression gate's reference, from the 20 s CI versions
# of the shipped scenarios (scenarios/ci/) with their default gains (paper-saturated).
# Run it deliberately after a change that is meant to move the metrics, and commit the diff with
# the reason. Tolerances in the existing baseline are kept.
# Usage: scripts/update_baseline.sh [BUILD_DIR=build]
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build}"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$build/cli/cranebench" run scenarios/ci/ --jobs 2 --trace-every 0 --quiet --out "$tmp" > /dev/null
"$build/cli/cranebench" check "$tmp/metrics.json" --baseline results/baseline.json --update \
  --description "CI regression baseline: scenarios/ci (20 s versions of the shipped scenarios), paper-saturated gains, default integrator (CVODE Adams rtol 1e-9, atol 1e-11, CVODE's own order)" \
  --command "scripts/update_baseline.sh"
