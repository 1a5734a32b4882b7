#!/usr/bin/env bash
# Builds the Debian package of cranebench and tries it for real: a Release build of what the package
# ships (no tests, no benchmarks), `cpack -G DEB` (packaging/CMakeLists.txt), `dpkg -I` of the .deb,
# `apt-get install` of it (root, or sudo), then the installed /usr/bin/cranebench from an unrelated
# folder: a 2 s run of harsh, `cranebench list` (which must show /usr/share/cranebench) and the Python
# reader imported as root with bytecode writing on. Then `apt-get remove`, which must leave nothing:
# no /usr/share/cranebench (no bytecode: the package's prerm), no dpkg warning.
# Usage: scripts/package.sh [BUILD_DIR] [extra cmake args...]
#   BUILD_DIR defaults to build-package/ (a folder of its own: the tests and benchmarks are switched
#   off there); the .deb is written to BUILD_DIR/package/.
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$PWD
dir="${1:-build-package}"
shift || true

fail() {
  echo "package.sh: $*" >&2
  exit 1
}
installed() {
  local status
  status=$(dpkg-query -W -f='${Status}' cranebench 2> /dev/null || true)
  [ "${status##* }" = installed ]
}

bash scripts/build.sh "$dir" -DCMAKE_BUILD_TYPE=Release -DCRANEBENCH_BUILD_TESTS=OFF \
  -DCRANEBENCH_BUILD_BENCH=OFF "$@"
rm -f "$dir"/package/cranebench_*.deb
cpack -G DEB --config "$dir/CPackConfig.cmake" -B "$PWD/$dir/package"
debs=("$PWD/$dir"/package/cranebench_*.deb)
deb=${debs[0]}
echo "== dpkg -I $deb"
dpkg -I "$deb"
contents=$(dpkg -c "$deb")
echo "== dpkg -c: $(wc -l <<< "$contents") entries"
for script in postinst prerm; do
  dpkg-deb --info "$deb" "$script" > /dev/null || fail "$deb has no $script"
done
grep -q ' \./usr/share/doc/cranebench/copyright$' <<< "$contents" ||
  fail "$deb has no /usr/share/doc/cranebench/copyright"
# The law interface (docs/writing-a-law.md): the header, the CMake package, the laws folder, the
# example laws' sources.
for entry in ./usr/include/cranebench/law.h ./usr/lib/cmake/cranebench/cranebench-config.cmake \
  ./usr/lib/cmake/cranebench/cranebench-targets.cmake ./usr/lib/cranebench/laws/ \
  ./usr/share/doc/cranebench/examples/laws/pd_swing.cpp; do
  grep -q " ${entry//./\\.}\$" <<< "$contents" || fail "$deb has no ${entry#.}"
done

share=/usr/share/cranebench
python_dir=$share/python
# The removal check below needs a clean start: what an earlier package left is not this one's.
if ! installed && [ -e "$share" ]; then
  fail "$share exists and no cranebench package is installed (left by an earlier one): remove it first"
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "== apt-get install --reinstall -y $deb"
$SUDO env DEBIAN_FRONTEND=noninteractive apt-get install --reinstall -y "$deb"

unset CRANEBENCH_DATA_DIR
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
echo "== in $work: $(command -v cranebench), $(cranebench --version)"
echo "== cranebench run harsh --set /simulation/duration_s=2 --out $work/x"
cranebench run harsh --set /simulation/duration_s=2 --out "$work/x"
ls -l "$work/x"
echo "== cranebench list"
cranebench list | tee list.txt
grep -Fxq "scenarios ($share):" list.txt || fail "the installed binary does not read $share"
echo "== the links of the installed documents"
/usr/bin/python3 "$repo/tests/install/check_doc_links.py" /usr /usr/share/doc/cranebench ||
  fail "broken links in /usr/share/doc/cranebench (above)"

# The Python reader: byte-compiled by postinst; imported as root (bytecode writing on, whatever the
# caller's environment says) on the run's outputs; and a .pyc of another Python version, as an
# import after an upgrade of python3 would leave, which prerm must remove too.
for source in "$python_dir"/cranebench_results/*.py; do
  name=$(basename "$source" .py)
  compgen -G "$python_dir/cranebench_results/__pycache__/$name.cpython-*.pyc" > /dev/null ||
    fail "postinst did not byte-compile $source"
done
if /usr/bin/python3 -c 'import numpy, h5py' 2> /dev/null; then
  echo "== the Python reader, imported as $(id -un)"
  $SUDO env -u PYTHONDONTWRITEBYTECODE PYTHONPATH="$python_dir" /usr/bin/python3 -c \
    'from cranebench_results import read_metrics; print(read_metrics("x/metrics.json").run_names()[0])'
fi
compiled=("$python_dir/cranebench_results/__pycache__/__init__".cpython-*.pyc)
$SUDO cp "${compiled[0]}" "$python_dir/cranebench_results/__pycache__/__init__.cpython-399.pyc"
echo "package.sh: $deb built, installed and run"

echo "== apt-get remove -y cranebench"
$SUDO env DEBIAN_FRONTEND=noninteractive apt-get remove -y cranebench 2>&1 | tee remove.log
if grep -i 'warning' remove.log; then fail "apt-get remove cranebench warned (above)"; fi
if installed; then fail "cranebench is still installed"; fi
for path in /usr/bin/cranebench "$share" /usr/share/doc/cranebench /usr/share/man/man1/cranebench.1.gz \
  /usr/share/bash-completion/completions/cranebench; do
  if [ -e "$path" ]; then
    find "$path" | head -20 >&2 || true
    fail "apt-get remove cranebench left $path"
  fi
done
echo "package.sh: $deb removed, nothing left behind"
