#!/usr/bin/env bash
# Builds the Debian package of cranebench and tries it for real: a Release build, `cpack -G DEB`
# (packaging/CMakeLists.txt), `dpkg -I` of the .deb, `apt-get install` of it (root, or sudo), then
# the installed /usr/bin/cranebench from an unrelated folder: a 2 s run of harsh and
# `cranebench list` (which must show /usr/share/cranebench). The package stays installed:
# `apt-get remove -y cranebench` removes it.
# Usage: scripts/package.sh [BUILD_DIR]   (default build/; the .deb is written to BUILD_DIR/package/)
set -euo pipefail
cd "$(dirname "$0")/.."
dir="${1:-build}"

bash scripts/build.sh "$dir" -DCMAKE_BUILD_TYPE=Release
rm -f "$dir"/package/cranebench_*.deb
cpack -G DEB --config "$dir/CPackConfig.cmake" -B "$PWD/$dir/package"
debs=("$PWD/$dir"/package/cranebench_*.deb)
deb=${debs[0]}
echo "== dpkg -I $deb"
dpkg -I "$deb"
echo "== dpkg -c: $(dpkg -c "$deb" | wc -l) entries"

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "== apt-get install -y $deb"
$SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y "$deb"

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
grep -Fxq "scenarios (/usr/share/cranebench):" list.txt ||
  { echo "package.sh: the installed binary does not read /usr/share/cranebench" >&2; exit 1; }
echo "package.sh: $deb built, installed and run"
