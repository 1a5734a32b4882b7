#!/usr/bin/env bash
# The law interface as installed (packaging/CMakeLists.txt): `cmake --install` into a temporary
# prefix; there the header (the source tree's, byte for byte), the CMake package, the laws folder
# (0755) holding exactly the shipped laws (laws/: lqr.so, shaped-pd.so, 0644, which the installed
# binary finds by name and runs in process) and the example laws' sources; then, with umask 022 as a user builds, out of tree
# and from an unrelated folder:
#   1. the installed examples (share/doc/cranebench/examples/laws) configured with
#      -DCMAKE_PREFIX_PATH=<prefix> and built: pd-swing.so, ngo-hong-smc-c.so, broken.so, each
#      exporting its entry alone, none writable by group or others;
#   2. a law of one file from an empty folder, as docs/writing-a-law.md starts one, both ways the
#      package offers: add_library(MODULE) + cranebench::law, and cranebench_add_law; the package's
#      version and variables;
#   3. THE PLUGIN PART (the host side of the interface): the installed cranebench runs the built
#      pd-swing.so on the shipped c3-initial-swing, by path (--controllers <path>) and by name
#      (CRANEBENCH_LAW_PATH=<folder> --controllers pd-swing); metrics.json names the law, the runs
#      are ok, the swing is reduced. It needs the host's loader (controllers/plugin_law.cpp): while
#      the source tree has none it is skipped, saying so; once it has, it must pass.
# Usage: test_law_package.sh CMAKE BUILD_DIR SOURCE_DIR C_COMPILER CXX_COMPILER
set -euo pipefail
cmake_command=$1
build_dir=$2
source_dir=$3
c_compiler=$4
cxx_compiler=$5
unset CRANEBENCH_DATA_DIR CRANEBENCH_LAW_PATH
umask 022

fail() {
  echo "FAIL: $*" >&2
  exit 1
}

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
tmp=$(cd "$tmp" && pwd -P)
prefix=$tmp/root/usr
"$cmake_command" --install "$build_dir" --prefix "$prefix" > "$tmp/install.log" ||
  { cat "$tmp/install.log" >&2; fail "cmake --install $build_dir --prefix $prefix"; }
bin=$prefix/bin/cranebench
examples=$prefix/share/doc/cranebench/examples/laws
laws_dir=$prefix/lib/cranebench/laws
package_dir=$(dirname "$(find "$prefix" -name cranebench-config.cmake -print -quit)")

# The layout.
cmp -s "$source_dir/include/cranebench/law.h" "$prefix/include/cranebench/law.h" ||
  fail "no $prefix/include/cranebench/law.h, or not the source tree's"
[ "$package_dir" = "$prefix/lib/cmake/cranebench" ] || fail "the CMake package is in '$package_dir'"
for f in cranebench-config.cmake cranebench-config-version.cmake cranebench-targets.cmake \
  cranebench-law.cmake; do
  [ -f "$package_dir/$f" ] || fail "no $package_dir/$f"
done
[ -d "$laws_dir" ] || fail "no laws folder $laws_dir"
[ "$(stat -c %a "$laws_dir")" = 755 ] || fail "$laws_dir is mode $(stat -c %a "$laws_dir"), not 755"
[ "$(ls -A "$laws_dir" | tr '\n' ' ')" = "lqr.so shaped-pd.so " ] ||
  fail "$laws_dir holds '$(ls -A "$laws_dir" | tr '\n' ' ')', not the shipped laws alone (lqr.so shaped-pd.so; the examples are not installed laws)"
for f in lqr.so shaped-pd.so; do
  [ "$(stat -c %a "$laws_dir/$f")" = 644 ] || fail "$laws_dir/$f is mode $(stat -c %a "$laws_dir/$f"), not 644"
done
for f in ngo_hong_smc.c pd_swing.cpp broken.c bench_law.cpp CMakeLists.txt README.md; do
  cmp -s "$source_dir/examples/laws/$f" "$examples/$f" || fail "$examples/$f is not examples/laws/$f"
done
if grep -rIlF "$source_dir" "$package_dir" "$examples"; then fail "installed files name the source folder"; fi
echo "ok: installed the header, the CMake package, the laws folder (755) with the shipped laws, and the examples"

# A law library as cranebench wants it: its entry alone exported, nobody but its owner may write it.
check_law() {
  local library=$1 exports mode
  [ -f "$library" ] || fail "no $library"
  exports=$(nm -D --defined-only --format=posix "$library" | awk '{ print $1 }')
  [ "$exports" = cranebench_law_v1 ] || fail "$library exports: $(echo $exports)"
  mode=$(stat -c %a "$library")
  [ $((8#$mode & 8#022)) = 0 ] || fail "$library is mode $mode: writable by group or others"
  mode=$(stat -c %a "$(dirname "$library")")
  [ $((8#$mode & 8#022)) = 0 ] || fail "$(dirname "$library") is mode $mode: writable by group or others"
}

# 1. The installed examples, out of tree.
work=$tmp/work
mkdir "$work"
cd "$work"
configure=(-DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_C_COMPILER="$c_compiler"
  -DCMAKE_CXX_COMPILER="$cxx_compiler")
"$cmake_command" -S "$examples" -B examples-build "${configure[@]}" > examples.log 2>&1 ||
  { cat examples.log >&2; fail "cmake -S $examples"; }
"$cmake_command" --build examples-build >> examples.log 2>&1 ||
  { cat examples.log >&2; fail "cmake --build of the installed examples"; }
for law in pd-swing ngo-hong-smc-c broken; do check_law "$work/examples-build/$law.so"; done
echo "ok: the installed examples built out of tree against $prefix (pd-swing.so, ngo-hong-smc-c.so, broken.so)"

# 2. A law from an empty folder, both ways; the package's version and variables.
mkdir my-law
cat > my-law/my_law.c << 'EOF'
#include "cranebench/law.h"
static int Init(const cranebench_init_args* a, void* m, char* s, size_t n) {
  (void)a, (void)m, (void)s, (void)n;
  return CRANEBENCH_OK;
}
static int Step(void* m, const double* g, const cranebench_measurement* x,
                const cranebench_reference* r, cranebench_output* o) {
  (void)m, (void)g, (void)r;
  o->force_N[0] = -x->qd[0];
  o->force_N[1] = -x->qd[1];
  return CRANEBENCH_OK;
}
static const cranebench_law kLaw = {CRANEBENCH_LAW_SIZES, "my-law", "u = -qd", 0, 0, 0, 0, 0,
                                    Init, Step};
CRANEBENCH_LAW_EXPORT const cranebench_law* cranebench_law_v1(void) { return &kLaw; }
EOF
version=$(sed -n 's/^project(cranebench VERSION \([0-9.]*\) .*/\1/p' "$source_dir/CMakeLists.txt")
[ -n "$version" ] || fail "no project version in $source_dir/CMakeLists.txt"
cat > my-law/CMakeLists.txt << EOF
cmake_minimum_required(VERSION 3.16)
project(my_law LANGUAGES C)
find_package(cranebench $version REQUIRED)
add_library(plain MODULE my_law.c)
target_link_libraries(plain PRIVATE cranebench::law)
set_target_properties(plain PROPERTIES PREFIX "" OUTPUT_NAME my-law-plain)
cranebench_add_law(my-law my_law.c)
foreach(variable CRANEBENCH_INCLUDE_DIR CRANEBENCH_LAW_DIR CRANEBENCH_EXECUTABLE
                 CRANEBENCH_LAW_ABI_VERSION cranebench_VERSION)
  message(STATUS "\${variable}=\${\${variable}}")
endforeach()
EOF
"$cmake_command" -S my-law -B my-law-build "${configure[@]}" > my-law.log 2>&1 ||
  { cat my-law.log >&2; fail "cmake -S my-law (find_package(cranebench $version))"; }
"$cmake_command" --build my-law-build >> my-law.log 2>&1 ||
  { cat my-law.log >&2; fail "cmake --build my-law-build"; }
check_law "$work/my-law-build/my-law.so"
[ -f my-law-build/my-law-plain.so ] || fail "add_library(MODULE) + cranebench::law built no my-law-plain.so"
abi=$(sed -n 's/^#define CRANEBENCH_LAW_ABI_VERSION \([0-9]*\)u$/\1/p' "$source_dir/include/cranebench/law.h")
for expected in "CRANEBENCH_INCLUDE_DIR=$prefix/include" "CRANEBENCH_LAW_DIR=$laws_dir" \
  "CRANEBENCH_EXECUTABLE=$bin" "CRANEBENCH_LAW_ABI_VERSION=$abi" "cranebench_VERSION=$version"; do
  grep -Fxq -- "-- $expected" my-law.log || { cat my-law.log >&2; fail "the package does not set $expected"; }
done
mkdir wrong-name && printf '%s\n' 'cmake_minimum_required(VERSION 3.16)' 'project(w LANGUAGES C)' \
  'find_package(cranebench REQUIRED)' 'cranebench_add_law(My_Law x.c)' > wrong-name/CMakeLists.txt
if "$cmake_command" -S wrong-name -B wrong-name-build "${configure[@]}" > wrong-name.log 2>&1; then
  fail "cranebench_add_law accepted the name My_Law"
fi
grep -q "is not a law name" wrong-name.log || { cat wrong-name.log >&2; fail "cranebench_add_law(My_Law): no reason given"; }
echo "ok: a law from an empty folder (find_package(cranebench $version), cranebench::law, cranebench_add_law; a bad name refused)"

# 3. The plugin part: the installed binary runs the law built out of tree.
if [ ! -f "$source_dir/controllers/plugin_law.cpp" ]; then
  echo "skip: the plugin part (running pd-swing.so with the installed cranebench): the source tree has no host loader yet (controllers/plugin_law.cpp)"
  echo "law package test: all checks passed (the plugin part skipped)"
  exit 0
fi
law=$work/examples-build/pd-swing.so
check_metrics() {
  local folder=$1
  /usr/bin/python3 - "$folder/metrics.json" << 'EOF' || fail "$folder/metrics.json (above)"
import json, sys
runs = json.load(open(sys.argv[1]))["runs"]
mine = [r for r in runs if r["controller"] == "pd-swing"]
assert len(mine) == 1, f"runs of pd-swing: {len(mine)} of {[r['controller'] for r in runs]}"
run = mine[0]
assert run["scenario"] == "c3-initial-swing", run["scenario"]
assert run["status"] == "ok", (run["status"], run["reason"])
assert run["metrics"]["w0.t_red_0.02rad_s"] is not None, "the swing never fell below 0.02 rad"
EOF
}
"$bin" run c3-initial-swing --controllers "$law" --no-isolate --set /simulation/duration_s=5 --out by-path --quiet \
  > by-path.txt 2>&1 || { cat by-path.txt >&2; fail "cranebench run c3-initial-swing --controllers $law"; }
check_metrics by-path
echo "ok: the installed cranebench runs $law by path"
CRANEBENCH_LAW_PATH=$work/examples-build "$bin" run c3-initial-swing --controllers pd-swing --no-isolate \
  --set /simulation/duration_s=5 --out by-name --quiet > by-name.txt 2>&1 ||
  { cat by-name.txt >&2; fail "CRANEBENCH_LAW_PATH=$work/examples-build cranebench run --controllers pd-swing"; }
check_metrics by-name
echo "ok: the installed cranebench finds pd-swing on CRANEBENCH_LAW_PATH"
# The shipped laws: found by name in the installed laws folder, listed as shipped, run in process.
"$bin" list > list.txt 2>&1 || { cat list.txt >&2; fail "cranebench list"; }
for name in lqr shaped-pd; do
  grep -Fq "library $laws_dir/$name.so (shipped with cranebench" list.txt ||
    { cat list.txt >&2; fail "cranebench list does not show $laws_dir/$name.so as shipped"; }
done
"$bin" run c3-initial-swing --controllers lqr,shaped-pd --gains retuned --set /simulation/duration_s=2 \
  --trace-every 0 --out shipped --quiet > shipped.txt 2>&1 ||
  { cat shipped.txt >&2; fail "the installed cranebench run --controllers lqr,shaped-pd"; }
/usr/bin/python3 - shipped/metrics.json << 'EOF' || fail "shipped/metrics.json (above)"
import json, sys
runs = json.load(open(sys.argv[1]))["runs"]
assert sorted(r["controller"] for r in runs) == ["lqr", "shaped-pd"], [r["controller"] for r in runs]
assert all(r["status"] == "ok" for r in runs), [(r["controller"], r["reason"]) for r in runs]
EOF
echo "ok: the installed cranebench finds the shipped lqr and shaped-pd by name and runs them"
echo "law package test: all checks passed"
