#!/usr/bin/env bash
# Writes the files generated from the field tables by `cranebench schema` (cli/schema_command.cpp):
#   scenarios/gain-set.schema.json         cranebench schema gain-set
#   scenarios/scenario.schema.json         cranebench schema scenario (its $defs/gainSet is the
#                                          gain-set schema without $schema and $id)
#   scenarios/tune.schema.json             cranebench schema tune (its $defs/integrator is the
#                                          scenario schema's /simulation/integrator)
#   scenarios/sweep.schema.json            cranebench schema sweep (likewise)
#   scenarios/README.md                    each block between GENERATED markers: the gain-set
#                                          key table (cranebench schema gain-set --markdown), the
#                                          key table of every scenario section with a field table
#                                          (cranebench schema scenario --markdown) and the tune
#                                          file's tables (cranebench schema tune --markdown), a
#                                          table per block, matched by its <!-- schema: ... --> line
#   scenarios/sweeps/README.md             likewise, the sweep file's tables (cranebench schema
#                                          sweep --markdown)
# Run it after changing a field table and commit the diff. With --check it writes nothing and
# fails (exit 1, with the diff) when a committed file differs from what it would write: the CTest
# schema_generated_files_current, as results/baseline.json is guarded by the regression gate.
# Usage: scripts/update_generated.sh [--check] [BINARY=build/cli/cranebench]
set -euo pipefail
cd "$(dirname "$0")/.."
check=false
if [[ ${1-} == --check ]]; then
  check=true
  shift
fi
binary="${1:-build/cli/cranebench}"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

mkdir -p "$tmp/scenarios/sweeps"
for kind in gain-set scenario tune sweep; do
  "$binary" schema "$kind" > "$tmp/scenarios/$kind.schema.json"
  "$binary" schema "$kind" --markdown > "$tmp/$kind-keys.md"
done

# The splices into the READMEs, hand-written around their generated blocks.
/usr/bin/python3 - "$tmp" <<'EOF'
import sys
tmp = sys.argv[1]
end = "<!-- END GENERATED -->"
# Each README and the kinds whose tables it holds.
READMES = {"scenarios/README.md": ("gain-set", "scenario", "tune"),
           "scenarios/sweeps/README.md": ("sweep",)}


def begin_line(kind):
    return ("<!-- BEGIN GENERATED: cranebench schema %s --markdown "
            "(scripts/update_generated.sh) -->" % kind)


for path, kinds in READMES.items():
    with open(path, encoding="utf-8") as f:
        readme = f.read()
    # The tables, each found by its "<!-- schema: ... -->" line (the first line of a table).
    tables, in_order = {}, {}
    for kind in kinds:
        with open("%s/%s-keys.md" % (tmp, kind), encoding="utf-8") as f:
            for table in f.read().split("\n\n"):
                table = table.strip("\n") + "\n"
                tables[table.split("\n", 1)[0]] = (begin_line(kind), table)
                in_order.setdefault(begin_line(kind), []).append(table.split("\n", 1)[0])
    seen = {}  # blocks of each kind so far

    def parent_of_first_place(marker):
        # "<!-- schema: tune /keys/alpha /keys/beta_N -->" -> "tune /keys"
        words = marker.split()
        return words[2] + " " + words[3].rsplit("/", 1)[0] if len(words) > 3 else marker
    # Every block between a BEGIN GENERATED line and the next END line is replaced by the table
    # of the same schema line; every table must have exactly one block.
    out, placed, at = [], set(), 0
    while True:
        starts = [(readme.find(begin_line(k), at), begin_line(k)) for k in kinds]
        starts = [(i, b) for i, b in starts if i >= 0]
        if not starts:
            out.append(readme[at:])
            break
        start, begin = min(starts)
        body_at = start + len(begin) + 1
        stop = readme.find(end + "\n", body_at)
        if readme[start + len(begin)] != "\n" or stop < 0:
            sys.exit("%s: '%s' without an '%s' line after it" % (path, begin, end))
        marker = readme[body_at:stop].split("\n", 1)[0]
        k = seen.get(begin, 0)
        seen[begin] = k + 1
        if marker not in tables and k < len(in_order.get(begin, [])):
            # A table whose places changed (a key added to a list of places, as the tune's keys
            # when a gain becomes tunable): the k-th table of the kind, if it is about the same
            # part of the document.
            candidate = in_order[begin][k]
            if parent_of_first_place(candidate) == parent_of_first_place(marker):
                marker = candidate
        if marker not in tables or tables[marker][0] != begin:
            sys.exit("%s: the block '%s' after '%s' is not a table `cranebench schema` "
                     "generates" % (path, marker, begin))
        if marker in placed:
            sys.exit("%s: the table '%s' is generated twice" % (path, marker))
        placed.add(marker)
        out.append(readme[at:body_at] + tables[marker][1])
        at = stop
    missing = sorted(set(tables) - placed)
    if missing:
        sys.exit("%s: no GENERATED block for %s: add the BEGIN GENERATED line of its kind, the "
                 "table's '<!-- schema: ... -->' line and '%s'" % (path, ", ".join(missing), end))
    with open(tmp + "/" + path, "w", encoding="utf-8") as f:
        f.write("".join(out))
EOF

stale=0
for file in scenarios/gain-set.schema.json scenarios/scenario.schema.json scenarios/tune.schema.json \
  scenarios/sweep.schema.json scenarios/README.md scenarios/sweeps/README.md; do
  if $check; then
    if ! diff -u "$file" "$tmp/$file"; then
      echo "FAIL: $file is not what \`cranebench schema\` generates: run scripts/update_generated.sh" >&2
      stale=1
    fi
  elif ! cmp -s "$file" "$tmp/$file"; then
    cp "$tmp/$file" "$file"
    echo "wrote $file"
  fi
done
if $check && [[ $stale -eq 0 ]]; then echo "generated files: all current"; fi
exit "$stale"
