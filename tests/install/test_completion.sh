#!/usr/bin/env bash
# The bash completion of cranebench: sources it (after bash-completion's library when installed,
# as an interactive shell would) and calls its function with COMP_WORDS / COMP_CWORD as bash does.
# Checks that every subcommand's options are exactly those its --help lists, the subcommands those
# `cranebench --help` lists, and the shipped names, controllers, files and folders it offers.
# Usage: test_completion.sh COMPLETION_FILE BINARY   (the binary whose shipped names are offered)
set -uo pipefail
completion=$1
binary=$2
failures=0
fail() {
  echo "FAIL: $*" >&2
  failures=$((failures + 1))
}

# Names are completed in an empty folder, files in one that holds only these: no other file names
# mix in.
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir "$work/empty" "$work/files" "$work/files/outdir"
touch "$work/files/my.json" "$work/files/notes.txt"
cd "$work/empty" || exit 1

if [ -f /usr/share/bash-completion/bash_completion ]; then
  set +u  # the library is not written for set -u
  # shellcheck disable=SC1091
  source /usr/share/bash-completion/bash_completion
fi
# shellcheck disable=SC1090
source "$completion" || { echo "FAIL: cannot source $completion" >&2; exit 1; }

# The completions, sorted, on one line, of the command line "cranebench WORD..." with the cursor at
# the end of the last word (give "" to complete a new word).
complete_words() {
  COMP_WORDS=("$binary" "$@")
  COMP_CWORD=$((${#COMP_WORDS[@]} - 1))
  COMP_LINE="${COMP_WORDS[*]}"
  # bash makes '=' a word of its own, but the line has no spaces around it
  COMP_LINE=${COMP_LINE// = /=}
  [[ $COMP_LINE == *" =" ]] && COMP_LINE="${COMP_LINE% =}="
  COMP_POINT=${#COMP_LINE}
  COMPREPLY=()
  _cranebench "$binary" "${COMP_WORDS[COMP_CWORD]}" "${COMP_WORDS[COMP_CWORD - 1]}" 2> /dev/null
  printf '%s\n' "${COMPREPLY[@]}" | sed '/^$/d' | sort | paste -sd ' ' -
}

expect() {
  local want=$1
  shift
  local got
  got=$(complete_words "$@")
  if [ "$got" = "$want" ]; then
    echo "ok: cranebench $*<TAB> -> $got"
  else
    fail "cranebench $*<TAB>: expected '$want', got '$got'"
  fi
}

# The options of `cranebench [SUB] --help`, sorted, on one line.
help_options() {
  "$binary" "$@" --help |
    awk '/^Options:$/ { on = 1; next } on && /^$/ { exit } on && /^  -/ {
           n = split($1, names, ","); for (i = 1; i <= n; i++) print names[i] }' |
    sort | paste -sd ' ' -
}

subcommands=$("$binary" --help |
  awk '/^Subcommands:$/ { on = 1; next } on && /^$/ { exit } on && /^  [a-z]/ { print $1 }' |
  sort | paste -sd ' ' -)
[ -n "$subcommands" ] || fail "no subcommands in '$binary --help'"

# In sync with --help.
expect "$subcommands" ""
expect "$(help_options)" -
for sub in $subcommands; do
  expect "$(help_options "$sub")" "$sub" -
done

# Subcommands, options, shipped names.
expect "run" r
expect "--gains" run --g
expect "paper paper-saturated retuned" run --gains ""
expect "paper paper-saturated" analyze --gains p
expect "harsh" run h
expect "rig-harsh" run ri
expect "c1-waves c2-uncertainty c3-initial-swing c4-impact" validate c
expect "harsh" run --gains retuned --jobs 2 h
expect "proposed-asmc,zhu-khayati-asmc" run --controllers proposed-asmc,z
expect "ngo-hong-smc passive proposed-asmc zhu-khayati-asmc" run --controllers ""
expect "--jobs" sweep --j
expect "erk erk-bs32 erk-dp54" run --integrator e
expect "reference" tune --integrator re
expect "" run --jobs ""
expect "" list ""
expect "gain-set" schema g
expect "--markdown" schema --m
# Files otherwise: sweep and check take JSON files (and folders), merge and --out folders.
cd "$work/files" || exit 1
expect "my.json" run --gains m
expect "outdir" run o
expect "outdir" merge o
expect "outdir" run --out ""
# --gains=VALUE: bash makes the '=' a word of its own.
expect "paper paper-saturated" run --gains = p
expect "my.json outdir paper paper-saturated retuned" run --gains =
expect "my.json outdir" sweep ""
expect "my.json" check --baseline m

if [ "$failures" -ne 0 ]; then
  echo "$failures completion check(s) failed" >&2
  exit 1
fi
echo "bash completion: all checks passed"
