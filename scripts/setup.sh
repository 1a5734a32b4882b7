#!/usr/bin/env bash
# Installs every Debian 12 package cranebench needs. Non-interactive and idempotent: when all
# packages are already present it does not touch apt at all. Must run as root (or via sudo).
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libsundials-dev libcli11-dev nlohmann-json3-dev
  libhdf5-dev hdf5-tools libdeflate-dev
  libbenchmark-dev libbenchmark-tools libgtest-dev libgmock-dev
  clang clang-format libclang-rt-14-dev
  python3 python3-numpy python3-matplotlib python3-h5py
  # `cranebench tune` (harness/tune): the derivative-free optimisers (CRS2, ESCH, DIRECT-L,
  # BOBYQA, Sbplx) of Debian's NLopt, its C++ header nlopt.hpp and CMake package
  libnlopt-cxx-dev
  # scripts/bench_compare.sh: compare.py (libbenchmark-tools) runs its Mann-Whitney U test with scipy
  python3-scipy
  # tests/schema/check_schemas.py (ctest schema_agrees_with_loader): the Draft 2020-12 validator
  # that checks scenarios/*.schema.json against the loader
  python3-jsonschema
  # tests/laws/lqr_vs_scipy.py (ctest lqr_vs_scipy): the LQR's Riccati solutions refined by
  # Newton's method in 60-digit arithmetic where SciPy's own solver is short of 1e-9
  python3-mpmath
  # the man page cranebench.1, generated at build time from the binary's --help (packaging/)
  help2man
  # the bash completion's library (completions/cranebench.bash uses its _init_completion and
  # _filedir; the ctest bash_completion loads it) and its folder for the install
  bash-completion
  # scripts/package.sh: cpack -G DEB finds the runtime dependencies with dpkg-shlibdeps
  dpkg-dev
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages already installed"
  exit 0
fi

echo "setup: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "setup: done"
