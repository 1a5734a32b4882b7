#!/usr/bin/python3
"""Builds the seed corpus and the dictionary of the fuzz targets from the shipped files.

Usage: make_corpus.py OUT_DIR

Writes OUT_DIR/<target>/seed-* (one directory per target of tests/fuzz/CMakeLists.txt) and
OUT_DIR/cranebench.dict (libFuzzer dictionary: every key and enum value of the JSON Schemas and
the sweep format, the workspace's file names, JSON pointer syntax). Inputs follow the segment
layout of fuzz_support.hpp: top.json NUL parent.json NUL --set ...

Shipped files refer to each other by relative paths the fuzz workspace does not have, so each is
rewritten: an `extends` of a shipped scenario or gain set becomes its bare name ("c1-waves",
"paper", which the loaders resolve to the shipped files) or "parent.json" with the parent's text
as the second segment; a table record becomes "record.csv" (the workspace's copy of
ss3-record.csv) or "parent.json" with a CSV as the second segment.
"""

import hashlib
import json
import os
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "scenarios"
NUL = b"\0"


def read(path):
    return path.read_bytes()


def bare_extends(text):
    """Rewrites every extends entry naming a shipped .json file to its bare name."""

    def repl(match):
        return '"' + Path(match.group(1)).stem + '"'

    # Only inside the extends member (a string or a list of strings).
    def fix(member):
        return re.sub(r'"((?:\.\./)?[A-Za-z0-9_.-]+\.json)"', repl, member.group(0))

    return re.sub(rb'"extends"\s*:\s*(\[[^\]]*\]|"[^"]*")'.decode(), fix, text)


def extends_to_parent(text):
    return re.sub(r'("extends"\s*:\s*)(\[[^\]]*\]|"[^"]*")', r'\1"parent.json"', text, count=1)


def extends_target(text, base_dir):
    """The file a single-string extends names, or None."""
    m = re.search(r'"extends"\s*:\s*"([^"]*)"', text)
    if not m:
        return None
    name = m.group(1)
    if not name.endswith(".json"):
        name += ".json"
    path = (base_dir / name).resolve()
    return path if path.exists() else None


class Corpus:
    def __init__(self, out):
        self.out = Path(out)

    def add(self, target, *segments):
        data = NUL.join(s.encode() if isinstance(s, str) else s for s in segments)
        d = self.out / target
        d.mkdir(parents=True, exist_ok=True)
        (d / ("seed-" + hashlib.sha1(data).hexdigest()[:16])).write_bytes(data)


def scenario_seeds(c):
    csv = read(DATA / "examples" / "ss3-record.csv").decode()
    csv_lines = csv.splitlines()
    # The record from t = -1 s: 20 Hz rows; keep the comments, the header and t <= 5.5 s.
    short_csv = "\n".join(csv_lines[:4 + 5 + 131]) + "\n"
    files = sorted(DATA.glob("*.json")) + sorted((DATA / "examples").glob("*.json"))
    files = [f for f in files if not f.name.endswith(".schema.json")]
    for f in files:
        text = read(f).decode()
        top = bare_extends(text).replace('"ss3-record.csv"', '"record.csv"')
        c.add("scenario", top)
        c.add("set_override", top, "/plant/payload_mass_kg=1.4", "/controllers/-=passive",
              "/ship/roll_deg=null", "/gain_overrides/lambda1=[100,100]")
        parent = extends_target(text, f.parent)
        if parent is not None:
            c.add("scenario", extends_to_parent(top), bare_extends(read(parent).decode()))
    table = read(DATA / "examples" / "table-harmonic.json").decode()
    table = bare_extends(table)
    c.add("scenario", table.replace('"ss3-record.csv"', '"parent.json"'), short_csv,
          "/simulation/duration_s=5")
    c1 = read(DATA / "c1-waves.json").decode()
    # --set overrides, including the gain set and the ship model.
    c.add("scenario", c1, "", "/plant/payload_mass_kg=1.4", "/gain_overrides/lambda1=[100,100]",
          "/controllers=[\"passive\",\"proposed-asmc\"]", "/simulation/duration_s=2")
    c.add("scenario", c1, "", "/ship/model=table", "/ship/roll_deg=null", "/ship/pitch_deg=null",
          '/ship/table={"file":"record.csv","units":"deg"}')
    c.add("scenario", c1, "", "/gains=parent.json")
    c.add("scenario", '{"extends": "c1-waves", "gains": "parent.json"}',
          read(DATA / "gains" / "paper.json").decode())
    # extends chains and cycles through the workspace files.
    c.add("scenario", '{"extends": "loop.json"}')
    c.add("scenario", '{"extends": "top.json"}')
    c.add("scenario", '{"extends": ["parent.json", "c1-waves"]}', '{"extends": "top.json"}')
    c.add("scenario", '{"extends": ["c1-waves", "parent.json"], "plant": {"rope_length_m": 0.5}}',
          '{"extends": "c4-impact", "plant": null}')


def gain_seeds(c):
    for f in sorted((DATA / "gains").glob("*.json")):
        text = read(f).decode()
        c.add("gain_set", bare_extends(text))
        parent = extends_target(text, f.parent)
        if parent is not None:
            c.add("gain_set", extends_to_parent(text), bare_extends(read(parent).decode()))
    c.add("gain_set", '{"extends": "loop.json"}')
    c.add("gain_set", '{"extends": ["parent.json", "paper"], "alpha": 2}', '{"extends": "top.json"}')


def sweep_seeds(c):
    for f in sorted((DATA / "sweeps").glob("*.json")):
        text = read(f).decode()
        c.add("sweep", text)
        # The base as a file: parent.json holding the shipped scenario it names.
        m = re.search(r'"base"\s*:\s*"([^"]*)"', text)
        if m:
            # A shipped name ("c4-impact") or a path relative to the sweep ("../examples/x.json").
            ref = m.group(1)
            path = (f.parent / ref) if ("/" in ref or ref.endswith(".json")) else DATA / (ref + ".json")
            base = read(path).decode()
            c.add("sweep", text.replace(m.group(0), '"base": "parent.json"', 1), bare_extends(base))


def ship_table_seeds(c):
    csv = read(DATA / "examples" / "ss3-record.csv").decode()
    lines = csv.splitlines()
    c.add("ship_table", "\n".join(lines[:404]) + "\n")
    c.add("ship_table", "t,roll,pitch\n0,0,0\n0.1,1,0.5\n0.2,0,1\n0.3,-1,0.5\n")
    c.add("ship_table", "# comment\n\nt_s,roll_rad,pitch_rad,heave_m\r\n0, 0.01, 0, 0.1\r\n"
          "0.05,0.02,0.01,0.2\r\n0.1,0.01,0.02,0.1\r\n0.15,0,0.01,0\r\n0.2,-0.01,0,-0.1\r\n")
    c.add("ship_table", "-1,0,0\n-0.9,1e-3,2\n-0.8,+3,-4e-2\n-0.7,0,0\n-0.6,1,1\n")


def dictionary(out):
    words = set()

    def walk(node):
        if isinstance(node, dict):
            for k, v in node.items():
                if k == "properties" and isinstance(v, dict):
                    words.update(v.keys())
                if k == "enum" and isinstance(v, list):
                    words.update(x for x in v if isinstance(x, str))
                walk(v)
        elif isinstance(node, list):
            for v in node:
                walk(v)

    for schema in DATA.glob("*.schema.json"):
        walk(json.loads(read(schema)))
    # The sweep format (harness/batch/sweep.hpp) has no schema.
    words.update(["base", "set", "controllers", "gains", "seed", "mode", "grid", "zip", "axes",
                  "name", "pointer", "pointers", "operation", "scale", "values", "linspace",
                  "random", "distribution", "uniform", "log-uniform", "normal", "low", "high",
                  "mean", "std", "samples"])
    words.update(["top.json", "parent.json", "loop.json", "record.csv", "c1-waves", "c4-impact",
                  "harsh", "paper", "paper-saturated", "retuned", "proposed-asmc",
                  "zhu-khayati-asmc", "ngo-hong-smc", "passive"])
    tokens = ['"' + w + '"' for w in sorted(words)]
    tokens += ["null", "true", "false", "-1", "0", "1e308", "1e-320", "-0", "1e400", "[]", "{}",
               "\\x00", "=", "/", "/-", "~0", "~1", "/plant/", "/ship/", "/simulation/",
               "\\x0a", "#", ",", "nan", "inf", "-inf"]

    def escape(t):
        return t.replace("\\", "\\\\").replace('"', '\\"') if "\\x" not in t else t.replace('"', '\\"')

    with open(out, "w") as f:
        for t in tokens:
            f.write('"' + escape(t) + '"\n')


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    out = Path(sys.argv[1])
    c = Corpus(out)
    scenario_seeds(c)
    gain_seeds(c)
    sweep_seeds(c)
    ship_table_seeds(c)
    dictionary(out / "cranebench.dict")
    for d in sorted(p for p in out.iterdir() if p.is_dir()):
        print(f"{d.name}: {len(list(d.iterdir()))} seeds")


if __name__ == "__main__":
    main()
