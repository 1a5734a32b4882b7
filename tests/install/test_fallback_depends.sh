#!/usr/bin/env bash
# The Debian package's fallback Depends (packaging/CMakeLists.txt: used when dpkg-shlibdeps is
# absent) against the binary: each library the binary links (its NEEDED entries, found by ldd) is
# provided by a package of the list (`dpkg -S`), and each package of the list provides one of them.
# Usage: test_fallback_depends.sh BINARY "DEPENDS"   (DEPENDS: "pkg, pkg (>= version), ...")
set -euo pipefail
binary=$1
depends=$2

fail() {
  echo "FAIL: $*" >&2
  exit 1
}
command -v dpkg > /dev/null || { echo "skip: no dpkg"; exit 0; }

# The package that owns a library file; Debian 12 is merged-/usr: ldd may name /lib/..., which
# dpkg knows as /usr/lib/... (or the other way round).
owner() {
  local path=$1 candidate
  for candidate in "$path" "/usr${path#/usr}" "${path#/usr}" "$(readlink -f "$path")"; do
    if dpkg -S "$candidate" 2> /dev/null | grep -v '^diversion' | head -1 | cut -d: -f1; then return; fi
  done
  return 1
}

declare -A listed provided
for entry in ${depends//,/ }; do
  case "$entry" in "("* | *")") continue ;; esac  # a version constraint: "(>=", "2.34)"
  listed[$entry]=1
done
[ ${#listed[@]} -gt 0 ] || fail "empty Depends list"

ldd_out=$(ldd "$binary")
mapfile -t needed < <(readelf -d "$binary" | sed -n 's/.*(NEEDED).*\[\(.*\)\]$/\1/p')
[ ${#needed[@]} -gt 0 ] || fail "readelf found no NEEDED libraries in $binary"
for soname in "${needed[@]}"; do
  path=$(awk -v lib="$soname" '$1 == lib && $2 == "=>" { print $3 }' <<< "$ldd_out")
  [ -n "$path" ] && [ "$path" != "not" ] || fail "ldd does not find $soname"
  package=$(owner "$path") || fail "no package owns $path ($soname)"
  provided[$package]+=" $soname"
  [ -n "${listed[$package]:-}" ] ||
    fail "$binary links $soname ($path, package $package): not in the Depends list '$depends'"
done
for package in "${!listed[@]}"; do
  [ -n "${provided[$package]:-}" ] ||
    fail "the Depends list names $package, which provides none of the libraries $binary links (${needed[*]})"
done
for package in "${!provided[@]}"; do echo "ok: $package:${provided[$package]}"; done
echo "fallback Depends: all checks passed"
