#!/usr/bin/env bash
# Writes the files generated from the field tables by `cranebench schema` (cli/schema_command.cpp):
#   scenarios/gain-set.schema.json         cranebench schema gain-set
#   scenarios/scenario.schema.json         cranebench schema scenario (its $defs/gainSet is the
#                                          gain-set schema without $schema and $id)
#   scenarios/tune.schema.json             its $defs/integrator: the scenario schema's
#                                          /properties/simulation/properties/integrator (the copy
#                                          that keeps the tune schema usable from its file alone)
#   scenarios/README.md                    each block between GENERATED markers: the gain-set
#                                          key table (cranebench schema gain-set --markdown) and
#                                          the key table of every scenario section with a field
#                                          table (cranebench schema scenario --markdown, a table
#                                          per block, matched by its <!-- schema: ... --> line)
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

mkdir -p "$tmp/scenarios"
"$binary" schema gain-set > "$tmp/scenarios/gain-set.schema.json"
"$binary" schema scenario > "$tmp/scenarios/scenario.schema.json"
"$binary" schema gain-set --markdown > "$tmp/gain-set-keys.md"
"$binary" schema scenario --markdown > "$tmp/scenario-keys.md"

# The splices into the two files that are hand-written around their generated parts.
/usr/bin/python3 - "$tmp" <<'EOF'
import json, sys
tmp = sys.argv[1]
gain_set_begin = ("<!-- BEGIN GENERATED: cranebench schema gain-set --markdown "
                  "(scripts/update_generated.sh) -->")
scenario_begin = ("<!-- BEGIN GENERATED: cranebench schema scenario --markdown "
                  "(scripts/update_generated.sh) -->")
end = "<!-- END GENERATED -->"

with open(tmp + "/scenarios/scenario.schema.json", encoding="utf-8") as f:
    scenario = json.load(f)
copy = scenario["properties"]["simulation"]["properties"]["integrator"]

with open("scenarios/tune.schema.json", encoding="utf-8") as f:
    text = f.read()
key = '\n    "integrator": '
defs = text.index('\n  "$defs": ')
at = text.index(key, defs) + len(key)
_, stop = json.JSONDecoder().raw_decode(text, at)
value = json.dumps(copy, indent=2, ensure_ascii=False).replace("\n", "\n    ")
with open(tmp + "/scenarios/tune.schema.json", "w", encoding="utf-8") as f:
    f.write(text[:at] + value + text[stop:])

with open("scenarios/README.md", encoding="utf-8") as f:
    readme = f.read()
# The tables, each found by its "<!-- schema: ... -->" line (the first line of a table).
tables = {}
for command, name in ((gain_set_begin, "gain-set-keys.md"), (scenario_begin, "scenario-keys.md")):
    with open(tmp + "/" + name, encoding="utf-8") as f:
        for table in f.read().split("\n\n"):
            table = table.strip("\n") + "\n"
            tables[table.split("\n", 1)[0]] = (command, table)
# Every block between a BEGIN GENERATED line and the next END line is replaced by the table of
# the same schema line; every table must have exactly one block.
out, placed, at = [], set(), 0
while True:
    starts = [(readme.find(b, at), b) for b in (gain_set_begin, scenario_begin)]
    starts = [(i, b) for i, b in starts if i >= 0]
    if not starts:
        out.append(readme[at:])
        break
    start, begin = min(starts)
    body_at = start + len(begin) + 1
    stop = readme.find(end + "\n", body_at)
    if readme[start + len(begin)] != "\n" or stop < 0:
        sys.exit("scenarios/README.md: '%s' without an '%s' line after it" % (begin, end))
    marker = readme[body_at:stop].split("\n", 1)[0]
    if marker not in tables or tables[marker][0] != begin:
        sys.exit("scenarios/README.md: the block '%s' after '%s' is not a table `cranebench "
                 "schema` generates" % (marker, begin))
    if marker in placed:
        sys.exit("scenarios/README.md: the table '%s' is generated twice" % marker)
    placed.add(marker)
    out.append(readme[at:body_at] + tables[marker][1])
    at = stop
missing = sorted(set(tables) - placed)
if missing:
    sys.exit("scenarios/README.md: no GENERATED block for %s: add '%s', the table's "
             "'<!-- schema: ... -->' line and '%s'" % (", ".join(missing), scenario_begin, end))
with open(tmp + "/scenarios/README.md", "w", encoding="utf-8") as f:
    f.write("".join(out))
EOF

stale=0
for file in scenarios/gain-set.schema.json scenarios/scenario.schema.json scenarios/tune.schema.json \
  scenarios/README.md; do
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
