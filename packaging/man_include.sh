#!/usr/bin/env bash
# Writes help2man's include file for the man page cranebench.1: the sections of STATIC.h2m, then a
# COMMANDS section with one subsection per subcommand, made from that subcommand's own --help (its
# description, usage, positionals, options, examples). The subcommands are those `cranebench --help`
# lists, so a new one is in the man page without a change here.
# Usage: man_include.sh BINARY STATIC.h2m OUT.h2m
set -euo pipefail
binary=$1
static=$2
out=$3

# Run by name from PATH, so that the usage lines say "cranebench", not the build folder.
bin_dir=$(cd "$(dirname "$binary")" && pwd)
cranebench() { PATH="$bin_dir:$PATH" CRANEBENCH_DATA_DIR='' command "$(basename "$binary")" "$@"; }

subcommands=$(cranebench --help |
  awk '/^Subcommands:$/ { on = 1; next } on && /^$/ { exit } on && /^  [a-z]/ { print $1 }')
if [ -z "$subcommands" ]; then
  echo "man_include.sh: no subcommands in '$binary --help'" >&2
  exit 1
fi

# CLI11's help as roff: the first line (the description) and runs of text as paragraphs, options as
# tagged paragraphs, examples as an indented literal block. With -v start=examples: the lines of an
# example block alone (the EXAMPLES section, from the footer of `cranebench --help`).
# shellcheck disable=SC2016  # an awk program
to_roff='
function esc(s) {
  gsub(/\\/, "\\e", s); gsub(/-/, "\\-", s)
  if (substr(s, 1, 1) == "." || substr(s, 1, 1) == quote) s = "\\&" s
  return s
}
function end_examples() { if (mode == "examples") { print ".fi"; print ".RE" } mode = "" }
BEGIN { if (start == "examples") { print ".RS"; print ".nf"; mode = "examples" } }
NR == 1 && start != "examples" { print esc($0); next }
/^$/ { end_examples(); next }
/^Usage: / { end_examples(); sub(/^Usage: /, ""); print ".PP"; print "\\fBUsage:\\fR " esc($0); next }
/^(Positionals|Options):$/ { end_examples(); print ".PP"; print "\\fB" $0 "\\fR"; mode = "options"; next }
/^Examples:$/ { end_examples(); print ".PP"; print "\\fBExamples:\\fR"; print ".RS"; print ".nf"
  mode = "examples"; next }
mode == "examples" && /^  / { print esc(substr($0, 3)); next }
mode == "options" && /^    / { sub(/^ +/, ""); print esc($0); next }
mode == "options" && /^  / {
  line = substr($0, 3)
  if (match(line, /   */)) { names = substr(line, 1, RSTART - 1); text = substr(line, RSTART + RLENGTH) }
  else { names = line; text = "" }
  print ".TP"; print "\\fB" esc(names) "\\fR"; if (text != "") print esc(text); next
}
mode == "text" { print esc($0); next }
{ end_examples(); print ".PP"; print esc($0); mode = "text" }
END { end_examples() }
'

tmp="$out.tmp"
{
  echo "[COMMANDS]"
  printf '%s\n' "Each command's options and examples, as \\fBcranebench\\fR \\fIcommand\\fR \\fB\\-\\-help\\fR prints them."
  for sub in $subcommands; do
    echo ".SS \"cranebench $sub\""
    cranebench "$sub" --help | awk -v quote="'" "$to_roff"
  done
  echo
  cat "$static"
  echo
  # In place of help2man's reading of the footer, which runs the example lines together.
  echo "[=EXAMPLES]"
  cranebench --help | sed '1,/^Examples:$/d' | awk -v quote="'" -v start=examples "$to_roff"
} > "$tmp"
mv "$tmp" "$out"
