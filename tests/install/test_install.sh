#!/usr/bin/env bash
# `cmake --install` into a temporary prefix, then, from an unrelated working folder, the installed
# binary: `run harsh` (1 s), a sweep (a shortened copy of the installed payload-rope.json, by
# shipped names), `list` showing the installed share folder, `validate` of an installed example;
# the layout (data as the source scenarios/ folder, documentation with its Debian copyright file,
# man page, completion, Python reader); CRANEBENCH_DATA_DIR overriding; the build-tree binary
# still on the source tree's files; the Debian package's postinst and prerm on this tree (bytecode
# made, then removed whatever imports added); every relative link of the installed documents; the
# installed data folders named by the README and the man page; and user-facing text that stands
# alone (no reference to files outside the repository).
# Usage: test_install.sh CMAKE BUILD_DIR SOURCE_DIR BUILD_BINARY MAN_PAGE(1|0)
set -euo pipefail
cmake_command=$1
build_dir=$2
source_dir=$3
build_binary=$4
man_page=$5
unset CRANEBENCH_DATA_DIR

fail() {
  echo "FAIL: $*" >&2
  exit 1
}

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
tmp=$(cd "$tmp" && pwd -P)  # /proc/self/exe has the links resolved: so must the expected paths
# The prefix is root/usr, as the package's /usr, so that its maintainer scripts can run on this tree
# with DPKG_ROOT=root.
root=$tmp/root
prefix=$root/usr
"$cmake_command" --install "$build_dir" --prefix "$prefix" > "$tmp/install.log" ||
  { cat "$tmp/install.log" >&2; fail "cmake --install $build_dir --prefix $prefix"; }
bin=$prefix/bin/cranebench
share=$prefix/share/cranebench
doc=$prefix/share/doc/cranebench
[ -x "$bin" ] || fail "no executable $bin"
echo "ok: installed into $prefix ($(find "$prefix" -type f | wc -l) files)"

# The data: every JSON and CSV file of scenarios/ at the same place, and nothing else (no C++, no
# CMakeLists.txt, no README: those are documentation). Not tune/fair/: the fair comparison's study
# (b) starts from results/fair/, which only the source tree has (scripts/fair_comparison.sh).
(cd "$source_dir/scenarios" && find . \( -path ./reader -o -path ./tune/fair \) -prune -o -type f \( -name '*.json' -o -name '*.csv' \) -print | sort) > "$tmp/want"
(cd "$share" && find . -path ./python -prune -o -type f -print | sort) > "$tmp/got"
diff "$tmp/want" "$tmp/got" > "$tmp/diff" || { cat "$tmp/diff" >&2; fail "share/cranebench differs from scenarios/"; }
for f in harsh.json gains/paper-saturated.json sweeps/payload-rope.json examples/ss3-record.csv \
  scenario.schema.json gain-set.schema.json; do
  [ -f "$share/$f" ] || fail "no $share/$f"
done
[ -f "$share/python/cranebench_results/__init__.py" ] || fail "no Python reader in $share/python"
for f in README.md ARCHITECTURE.md LICENSE docs/design.md results/REPORT.md results/FAIR_COMPARISON.md scenarios/README.md \
  scenarios/sweeps/README.md; do
  [ -f "$doc/$f" ] || fail "no $doc/$f"
done
[ -f "$prefix/share/bash-completion/completions/cranebench" ] || fail "no bash completion"
echo "ok: layout (data as scenarios/, docs, Python reader, completion)"

# The copyright file of Debian policy 12.5, machine-readable, made from LICENSE: MIT, its text as
# the License paragraph (one leading space a line, an empty line as " .").
copyright=$doc/copyright
[ -f "$copyright" ] || fail "no $copyright"
head -1 "$copyright" | grep -Fxq 'Format: https://www.debian.org/doc/packaging-manuals/copyright-format/1.0/' ||
  fail "$copyright: not in the machine-readable format (first line: $(head -1 "$copyright"))"
grep -Fxq 'Files: *' "$copyright" || fail "$copyright: no 'Files: *' paragraph"
grep -Fxq "Copyright: $(sed -n 's/^Copyright (c) //p' "$source_dir/LICENSE")" "$copyright" ||
  fail "$copyright: not LICENSE's copyright holders"
[ "$(grep -c '^License: MIT$' "$copyright")" = 2 ] || fail "$copyright: the licence is not named MIT"
sed -n '/^License: MIT$/,$p' "$copyright" | sed '1,/^License: MIT$/d' | sed -e 's/^ //' -e 's/^\.$//' \
  > "$tmp/copyright.text"
sed '1,/^Copyright (c)/d' "$source_dir/LICENSE" | sed '/./,$!d' > "$tmp/license.text"
diff "$tmp/license.text" "$tmp/copyright.text" > "$tmp/copyright.diff" ||
  { cat "$tmp/copyright.diff" >&2; fail "$copyright: the licence text differs from LICENSE"; }
echo "ok: $copyright (machine-readable, MIT, the text of LICENSE)"

# From an unrelated folder: the installed binary must find its data from its own location.
work=$tmp/work
mkdir "$work"
cd "$work"

"$bin" list > list.txt || fail "cranebench list"
grep -Fxq "scenarios ($share):" list.txt || { cat list.txt >&2; fail "list does not show $share"; }
grep -Fxq "gain sets ($share/gains):" list.txt || fail "list does not show $share/gains"
echo "ok: cranebench list shows $share and $share/gains"

"$bin" run harsh --set /simulation/duration_s=1 --out o --quiet > run.txt ||
  { cat run.txt >&2; fail "cranebench run harsh exited $?"; }
for f in metrics.json metrics.csv traces.h5; do [ -s "o/$f" ] || fail "run: no o/$f"; done
for law in proposed-asmc zhu-khayati-asmc ngo-hong-smc; do
  grep -q "\"controller\": \"$law\"" o/metrics.json || fail "run: no $law in metrics.json"
done
grep -q '"w0.peak_swing_rad"' o/metrics.json || fail "run: no metrics in metrics.json"
echo "ok: cranebench run harsh (1 s): exit 0, metrics of the three laws"

# A sweep: the installed payload-rope.json, shortened to 0.5 s runs, its base and gains still named
# by shipped name (resolved in the installed share folder).
sed 's#"/simulation/duration_s=20"#"/simulation/duration_s=0.5"#' "$share/sweeps/payload-rope.json" > short.json
grep -q 'duration_s=0.5' short.json || fail "payload-rope.json no longer sets duration_s=20"
grep -q '"base": "c1-waves"' short.json || fail "payload-rope.json: base is not the shipped name"
"$bin" sweep short.json --jobs 2 --out s --quiet > sweep.txt ||
  { cat sweep.txt >&2; fail "cranebench sweep exited $?"; }
for f in metrics.json aggregate.json; do [ -s "s/$f" ] || fail "sweep: no s/$f"; done
echo "ok: cranebench sweep (payload-rope, 16 points x 3 laws, 0.5 s, --jobs 2)"

"$bin" validate "$share/examples/table-harmonic.json" rig-harsh "$share/gains/retuned.json" > validate.txt ||
  { cat validate.txt >&2; fail "cranebench validate of installed files"; }
echo "ok: cranebench validate (an example with its CSV record, a shipped name, a gain set)"

# CRANEBENCH_DATA_DIR still overrides; the build-tree binary still reads the source tree.
# (The listings go to files first: `list | grep -q` under pipefail fails when grep has stopped
# reading before the binary has written its last line, SIGPIPE.)
CRANEBENCH_DATA_DIR=$source_dir/scenarios "$bin" list > list-data-dir.txt ||
  fail "cranebench list with CRANEBENCH_DATA_DIR exited $?"
grep -Fxq "scenarios ($source_dir/scenarios):" list-data-dir.txt ||
  fail "CRANEBENCH_DATA_DIR does not override the installed folder"
"$build_binary" list > list-build.txt || fail "the build-tree binary's list exited $?"
grep -Fxq "scenarios ($source_dir/scenarios):" list-build.txt ||
  fail "the build-tree binary does not read $source_dir/scenarios"
echo "ok: CRANEBENCH_DATA_DIR overrides; the build-tree binary reads $source_dir/scenarios"

# The Debian package's postinst (packaging/deb/), run on this tree as dpkg runs it on / (DPKG_ROOT):
# it byte-compiles the Python reader. prerm, below, must leave exactly the installed files.
find "$root" | sort > "$tmp/installed"
maintainer_scripts=$build_dir/packaging/deb
DPKG_ROOT=$root sh "$maintainer_scripts/postinst" configure || fail "postinst configure exited $?"
for source in "$share"/python/cranebench_results/*.py; do
  name=$(basename "$source" .py)
  compgen -G "$share/python/cranebench_results/__pycache__/$name.cpython-*.pyc" > /dev/null ||
    fail "postinst did not byte-compile $source"
done
echo "ok: postinst byte-compiles the Python reader"

# The Python reader, from its installed place, on the run's outputs (needs python3-numpy, -h5py);
# bytecode writing on, whatever the caller's environment says, as for a user who imports it.
if /usr/bin/python3 -c 'import numpy, h5py' 2> /dev/null; then
  env -u PYTHONDONTWRITEBYTECODE PYTHONPATH="$share/python" /usr/bin/python3 - << 'EOF' || fail "Python reader"
from cranebench_results import open_traces, read_metrics
m = read_metrics("o/metrics.json")
assert "harsh/proposed-asmc" in m.run_names(), m.run_names()
with open_traces("o") as tr:
    assert tr.run("harsh/proposed-asmc").t[-1] > 0.9
EOF
  echo "ok: the Python reader from $share/python"
else
  echo "skip: the Python reader (no python3-numpy / python3-h5py)"
fi

# prerm: whatever bytecode there is now (postinst's, the import's, a .pyc of another Python version
# as an import after an upgrade of python3 leaves) goes, so that dpkg can remove every folder.
pycache=$share/python/cranebench_results/__pycache__
cp "$(compgen -G "$pycache/__init__.cpython-*.pyc" | head -1)" "$pycache/__init__.cpython-399.pyc"
DPKG_ROOT=$root sh "$maintainer_scripts/prerm" remove || fail "prerm remove exited $?"
find "$root" | sort > "$tmp/after-prerm"
diff "$tmp/installed" "$tmp/after-prerm" > "$tmp/prerm.diff" ||
  { cat "$tmp/prerm.diff" >&2; fail "after prerm, the tree is not the installed one"; }
echo "ok: prerm leaves exactly the installed files (no bytecode of any Python version)"

# The man page: every section of packaging/cranebench.h2m and every subcommand, no build path.
if [ "$man_page" = 1 ]; then
  page=$prefix/share/man/man1/cranebench.1.gz
  [ -f "$page" ] || fail "no $page"
  gzip -dc "$page" > man.txt
  for section in NAME SYNOPSIS DESCRIPTION '"EXIT STATUS"' ENVIRONMENT FILES '"SEE ALSO"' COMMANDS; do
    grep -q "^\.SH $section" man.txt || fail "man page: no section $section"
  done
  for sub in run validate list sweep merge check analyze; do
    grep -q "^\.SS \"cranebench $sub\"" man.txt || fail "man page: no subsection for $sub"
  done
  grep -q 'CRANEBENCH_DATA_DIR' man.txt || fail "man page: no CRANEBENCH_DATA_DIR"
  # FILES names the shipped scenarios and gain sets in words: every name `list` prints (the files
  # of the installed share folder) must be there.
  names=$(awk '/^(scenarios|gain sets) \(/ { on = 1; next } /^controllers:$/ { on = 0 }
               on && /^  [^ ]/ { print $1 }' list.txt)
  [ -n "$names" ] || fail "no shipped names in list.txt"
  for name in $names; do
    grep -Fq "\\fB${name//-/\\-}\\fR" man.txt || fail "man page: FILES does not name the shipped $name"
  done
  if grep -Fq "$build_dir" man.txt; then fail "man page names the build folder $build_dir"; fi
  if command -v man > /dev/null; then
    MANWIDTH=100 man -l "$page" 2> man.err > man.rendered || fail "man -l $page"
    grep -q 'cranebench sweep' man.rendered || fail "man page does not render"
  fi
  echo "ok: man page (sections, every subcommand)"
else
  echo "skip: the man page (help2man not found at configure time)"
fi

# Every folder of the installed data is named where the README's install table and the man page
# (ENVIRONMENT: the shipped files; FILES: one entry each) say what is installed.
readme_row=$(grep -F '| `share/cranebench/` |' "$doc/README.md") || fail "README: no install-table row for share/cranebench/"
environment=$(sed -n '/^\.SH ENVIRONMENT/,/^\.SH /p' man.txt 2> /dev/null || true)
for folder in "$share"/*/; do
  folder=$(basename "$folder")
  [ "$folder" = python ] && continue  # a row and a FILES entry of its own, no shipped names
  grep -Fq "\`$folder/\`" <<< "$readme_row" || fail "README: the install table omits $folder/ of share/cranebench"
  if [ "$man_page" = 1 ]; then
    grep -Fq "$folder/" <<< "$environment" || fail "man page: ENVIRONMENT omits $folder/"
    grep -Fxq ".I share/cranebench/$folder/" man.txt || fail "man page: FILES omits share/cranebench/$folder/"
  fi
done
echo "ok: the README's install table and the man page name every installed data folder"

# Every relative link of the installed documents resolves inside the prefix (check_doc_links.py),
# and the checker does see a broken link, image and anchor.
links_checker=$(dirname "$0")/check_doc_links.py
mkdir -p "$tmp/links" && printf '%s\n' '# Title' '[ok](#title) [gone](gone.md)' '![figure](figures/none.png)' \
  '[anchor](#none)' '`[code](not-a-link.md)`' > "$tmp/links/a.md"
if /usr/bin/python3 "$links_checker" "$tmp/links" "$tmp/links" > links-self.txt; then
  fail "check_doc_links.py passes broken links"
fi
for expected in "a.md:2: broken link 'gone.md'" "a.md:3: broken link 'figures/none.png'" \
  "a.md:4: broken link '#none': no heading or anchor 'none'" "4 relative links in 1 documents, 3 broken"; do
  grep -Fq "$expected" links-self.txt || { cat links-self.txt >&2; fail "check_doc_links.py: no '$expected'"; }
done
/usr/bin/python3 "$links_checker" "$prefix" "$doc" > links.txt ||
  { cat links.txt >&2; fail "broken links in the installed documents (above)"; }
echo "ok: $(tail -1 links.txt) (the installed documents in $doc)"

# The completion, installed, with the installed binary (names from the installed share folder).
bash "$(dirname "$0")/test_completion.sh" "$prefix/share/bash-completion/completions/cranebench" \
  "$bin" > completion.txt || { cat completion.txt >&2; fail "the installed bash completion"; }
echo "ok: the installed bash completion"

# User-facing text stands alone: no reference to files outside the repository (the project's
# specification, a folder beside the repository, the paper's file): cite docs/design.md#section or
# the paper's equation numbers instead. The patterns are written with a bracket so that this file
# does not itself contain what it looks for. The installed tree (man page uncompressed), list and every --help.
{
  "$bin" --help
  for sub in run validate list sweep merge check analyze; do "$bin" "$sub" --help; done
  cat list.txt
} > texts.txt
patterns=(-e 'SP[E]C §' -e 'SP[E]C\.md' -e '\.\./sh[a]red' -e 'sh[a]red/paper')
texts=("$prefix/share" texts.txt)
[ -f man.txt ] && texts+=(man.txt)
if grep -rIn "${patterns[@]}" "${texts[@]}"; then
  fail "user-facing text refers to files outside the repository (above)"
fi
if grep -rIlF "$source_dir" "$share" "$doc"; then fail "installed files name the source folder"; fi
echo "ok: installed text, list and --help stand alone"

# A data folder that cannot serve is named, with why it is the one in use and what is wrong: the
# variable (a relative folder from the working directory), then the installed folder itself (last:
# it breaks the installed tree).
expect_error() {
  local want=$1
  shift
  local got
  got=$("$@" 2>&1 > /dev/null) && fail "$* exited 0"
  [ "$got" = "cranebench: error: $want" ] || fail "$*: expected 'cranebench: error: $want', got '$got'"
}
expect_error "c1-waves:/: unknown shipped scenario 'c1-waves': the data folder 'no-such-folder' (from CRANEBENCH_DATA_DIR, relative to the working directory '$work') does not exist" \
  env CRANEBENCH_DATA_DIR=no-such-folder "$bin" run c1-waves
rm "$share/gains/paper-saturated.json"
mkfifo "$share/gains/paper-saturated.json"
expect_error "$share/c1-waves.json:/gains: shipped gain set 'paper-saturated': '$share/gains/paper-saturated.json' in the data folder '$share' (the installed one, beside the binary '$bin') is not a regular file (a FIFO or pipe)" \
  "$bin" validate "$share/harsh.json"
echo "ok: an unusable data folder is named, with CRANEBENCH_DATA_DIR or as the installed one"
echo "install test: all checks passed"
