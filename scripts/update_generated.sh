#!/usr/bin/env bash
# Writes the files generated from the field tables by `cranebench schema` (cli/schema_command.cpp):
#   scenarios/gain-set.schema.json         cranebench schema gain-set
#   scenarios/scenario.schema.json         cranebench schema scenario (its $defs/gainSet is the
#                                          gain-set schema without $schema and $id)
#   scenarios/tune.schema.json             its $defs/integrator: the scenario schema's
#                                          /properties/simulation/properties/integrator (the copy
#                                          that keeps the tune schema usable from its file alone)
#   scenarios/README.md                    the block between the GENERATED markers:
#                                          cranebench schema gain-set --markdown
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

# The splices into the two files that are hand-written around their generated parts.
/usr/bin/python3 - "$tmp" <<'EOF'
import json, sys
tmp = sys.argv[1]
begin = "<!-- BEGIN GENERATED: cranebench schema gain-set --markdown (scripts/update_generated.sh) -->"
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
with open(tmp + "/gain-set-keys.md", encoding="utf-8") as f:
    table = f.read()
if readme.count(begin) != 1 or readme.count(end) != 1:
    sys.exit("scenarios/README.md: expected one '%s' and one '%s' line" % (begin, end))
head, rest = readme.split(begin + "\n")
_, tail = rest.split(end + "\n")
with open(tmp + "/scenarios/README.md", "w", encoding="utf-8") as f:
    f.write(head + begin + "\n" + table + end + "\n" + tail)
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
