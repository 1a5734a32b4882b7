#!/usr/bin/python3
"""The JSON Schemas of scenarios, gain sets, tune and sweep files against the loader (Debian's
validator).

  check_schemas.py --binary CRANEBENCH --source-dir SOURCE_DIR

Run with Debian's /usr/bin/python3 (python3-jsonschema >= 4.10, Draft 2020-12). Checks:
  1. the schemas are valid Draft 2020-12 schemas (check_schema), every object in them sets
     additionalProperties false and every number carries its [unit]; each is usable from its file
     alone, offline: every $ref is local, and what it takes from another schema is a copy under
     its $defs equal to the original (BUNDLED). Every check below validates with
     Draft202012Validator(schema), no registry, the network disabled;
  2. every shipped file is valid under its schema and accepted by `cranebench validate`:
     scenarios/*.json and scenarios/examples/*.json (scenario), scenarios/gains/*.json (gain set),
     by `cranebench tune FILE --check`: scenarios/tune/*.json (tune file), and by `cranebench sweep
     FILE --check`: scenarios/sweeps/*.json (sweep file), as written; and as the loader resolves
     it (`cranebench validate FILE... --print-resolved`, scenarios and gain sets:
     extends applied, no `extends` left): a scenario's resolved document under the scenario schema
     and its resolved gain set (gain_overrides applied) under the gain-set schema, a gain set's
     resolved document under the gain-set schema;
  3. the corpus tests/schema/corpus: the schema's verdict equals the loader's (`cranebench validate
     FILE`: exit 0 accepted, exit 2 refused) for every file in accepted/ and refused/; a refused
     file's two errors point at the same place (one pointer is the other or below it); files in
     loader-only/ break a rule the schemas say they cannot express (cross-field, inherited, a named
     file that must exist): the schema accepts them and the loader refuses them. Files in a folder
     named gains/ are gain sets, as for `cranebench validate`; in a folder named tune/ tune files,
     whose loader verdict is `cranebench tune FILE --check`'s; in a folder named sweeps/ sweep
     files (`cranebench sweep FILE --check`);
  4. cases generated from the scenario and gain-set schemas: every property set to its default
     (or first example), to null, and an unknown key in every object, with the value 1 and null:
     the two verdicts agree. Not for tune and sweep files: whether a bound is valid depends on the
     key and the starting gain set, whether an axis is on the base it points into (the loader's
     rules), so their corpus covers them;
  5. the key tables of scenarios/README.md ("Scenario keys", "Gain-set keys", "Tune files") and
     scenarios/sweeps/README.md ("Sweep file"):
     each table's
     `<!-- schema: DOCUMENT /place ... -->` marker names where its keys live; every key in a table
     is a property there, every property of the schemas is in a table, and a default the table
     states is the schema's default.
Every failure names the file (or case), both verdicts, the schema's error and the loader's stderr.
The last line is "N passed, M failed"; the exit code is 0 when nothing failed.
"""

import argparse
import importlib.metadata
import json
import math
import os
import re
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor

try:
    import jsonschema
    from jsonschema import Draft202012Validator
except ImportError:
    print("FAIL: %s cannot import jsonschema (apt-get install python3-jsonschema, or run "
          "scripts/setup.sh)" % sys.executable)
    sys.exit(1)

SCHEMAS = {"scenario": "scenario.schema.json", "gain-set": "gain-set.schema.json",
           "tune": "tune.schema.json", "sweep": "sweep.schema.json"}
# The folder a file sits in says what it is, as for `cranebench validate` (gains/) and tune files.
FOLDER_KINDS = {"gains": "gain-set", "tune": "tune", "sweeps": "sweep"}
# Each schema is usable from its file alone, offline (an editor, Draft202012Validator(schema) with
# no registry): what it takes from another schema is a copy under its own $defs, and every $ref is
# local. The copies, (kind, $ref) -> (the kind and place of the original): a copy of a whole schema
# leaves out its $schema and $id. Check 1 holds each copy equal to its original. Every schema and
# copy is generated (`cranebench schema KIND`, scripts/update_generated.sh, ctest
# schema_generated_files_current).
BUNDLED = {("scenario", "#/$defs/gainSet"): ("gain-set", ""),
           ("tune", "#/$defs/integrator"): ("scenario", "/properties/simulation/properties/integrator"),
           ("sweep", "#/$defs/integrator"): ("scenario",
                                             "/properties/simulation/properties/integrator")}


def no_network(*args, **kwargs):
    raise OSError("check_schemas.py: network access disabled (a schema must resolve offline)")


# Every schema is used as its file alone: a $ref that left the file would try the network here.
import socket  # noqa: E402
socket.socket.connect = no_network
socket.create_connection = no_network


class Report:
    def __init__(self, verbose=False):
        self.passed = 0
        self.failures = []
        self.verbose = verbose

    def check(self, ok, message):
        if ok:
            self.passed += 1
        else:
            self.failures.append(message)
        return ok


# ---------------------------------------------------------------------------------------------
# Strict JSON, as the loader reads it (json/json_document.hpp): no duplicate keys, no NaN
# or Infinity, no number outside the range of a double. Python's json would take all three.

class NotStrictJson(ValueError):
    pass


def _no_duplicates(pairs):
    out = {}
    for key, value in pairs:
        if key in out:
            raise NotStrictJson("duplicate key %r" % key)
        out[key] = value
    return out


def _finite_float(text):
    value = float(text)
    if not math.isfinite(value):
        raise NotStrictJson("number %s is out of the range of a double" % text)
    return value


def _finite_int(text):
    value = int(text)
    try:
        float(value)
    except OverflowError:
        raise NotStrictJson("number %s is out of the range of a double" % text) from None
    return value


def _no_constant(name):
    raise NotStrictJson("%s is not JSON" % name)


def parse_strict(text):
    return json.loads(text, object_pairs_hook=_no_duplicates, parse_float=_finite_float,
                      parse_int=_finite_int, parse_constant=_no_constant)


def load_strict(path):
    with open(path, encoding="utf-8") as f:
        return parse_strict(f.read())


# ---------------------------------------------------------------------------------------------
# The schemas and their verdicts

def pointer(path):
    """RFC 6901 pointer of a jsonschema error path."""
    return "".join("/" + str(p).replace("~", "~0").replace("/", "~1") for p in path)


class Schemas:
    def __init__(self, scenario_dir):
        self.documents = {}
        for kind, name in SCHEMAS.items():
            self.documents[kind] = load_strict(os.path.join(scenario_dir, name))
        # Each from its file alone: no registry, no store of the other schemas.
        self.validators = {kind: Draft202012Validator(doc) for kind, doc in self.documents.items()}

    def verdict(self, kind, text):
        """(accepted, error): error is "" or "POINTER: message (schema path; description)"."""
        try:
            instance = parse_strict(text)
        except (NotStrictJson, ValueError) as e:
            return False, "/: not strict JSON: %s" % e
        error = jsonschema.exceptions.best_match(self.validators[kind].iter_errors(instance))
        if error is None:
            return True, ""
        described = error.schema.get("description", "") if isinstance(error.schema, dict) else ""
        described = re.split(r"(?<=[.;])\s", described, maxsplit=1)[0]  # its first sentence
        return False, "%s: %s (schema %s%s)" % (
            pointer(error.absolute_path) or "/", error.message,
            "/".join(str(p) for p in error.absolute_schema_path),
            "; " + described if described else "")

    def resolve(self, kind, node):
        """Follows $ref (a copy of another schema's part is followed to the original, so places
        keep the kind they belong to); returns (kind, schema)."""
        while isinstance(node, dict) and "$ref" in node:
            ref = node["$ref"]
            if (kind, ref) in BUNDLED:
                kind, fragment = BUNDLED[(kind, ref)]
            else:
                fragment = ref.partition("#")[2]
            node = self.documents[kind]
            for token in [t for t in fragment.split("/") if t]:
                node = node[token.replace("~1", "/").replace("~0", "~")]
        return kind, node


def types_of(schema):
    t = schema.get("type", [])
    return [t] if isinstance(t, str) else list(t)


def refers_to_other_document(prop):
    """gain_overrides: a gain set, walked as its own document."""
    refs = [prop.get("$ref", "#")] + [o.get("$ref", "#") for o in prop.get("anyOf", [])]
    return any(r in {ref for _, ref in BUNDLED} for r in refs)


class Place:
    """An object schema at its place in an instance: "/ship/table", "/a/list/*" for list items."""

    def __init__(self, kind, path, schema):
        self.kind, self.path, self.schema = kind, path, schema


def places(schemas, kind):
    """Every object of a schema document, by instance place; arrays of objects as "/*"."""
    out = []

    def walk(kind_, path, schema):
        out.append(Place(kind_, path, schema))
        for key, prop in schema.get("properties", {}).items():
            if refers_to_other_document(prop):
                continue
            k, resolved = schemas.resolve(kind_, prop)
            if "properties" in resolved and "object" in types_of(prop) + types_of(resolved):
                walk(k, path + "/" + key, resolved)
            elif "array" in types_of(prop) and "items" in resolved:
                k2, items = schemas.resolve(k, resolved["items"])
                if "properties" in items:
                    walk(k2, path + "/" + key + "/*", items)

    walk(kind, "", schemas.documents[kind])
    return out


# ---------------------------------------------------------------------------------------------
# The loader's verdict

class Loader:
    def __init__(self, binary, work_dir):
        self.binary = binary
        self.work_dir = work_dir
        self.count = 0

    def verdict(self, path, kind):
        """(accepted, stderr or stdout); raises on an exit code other than 0 and 2."""
        command = [kind, path, "--check"] if kind in ("tune", "sweep") else ["validate", path]
        r = subprocess.run([self.binary, *command], capture_output=True, text=True, timeout=120)
        if r.returncode not in (0, 2):
            raise RuntimeError("cranebench validate %s exited %d: %s%s"
                               % (path, r.returncode, r.stdout, r.stderr))
        return r.returncode == 0, (r.stderr if r.returncode else r.stdout).strip()

    def resolved(self, paths):
        """The documents `cranebench validate PATH... --print-resolved` prints, one per path."""
        r = subprocess.run([self.binary, "validate", *paths, "--print-resolved"],
                           capture_output=True, text=True, timeout=300)
        if r.returncode != 0:
            raise RuntimeError("cranebench validate --print-resolved exited %d: %s"
                               % (r.returncode, r.stderr))
        docs = [json.loads(line) for line in r.stdout.splitlines() if line.strip()]
        if len(docs) != len(paths):
            raise RuntimeError("cranebench validate --print-resolved printed %d documents for %d "
                               "files" % (len(docs), len(paths)))
        return docs

    def write(self, kind, document, name):
        """Writes a generated document where validate reads it as `kind`; returns the path."""
        self.count += 1
        folder = os.path.join(self.work_dir, {v: k for k, v in FOLDER_KINDS.items()}.get(kind, ""),
                              "")
        os.makedirs(folder, exist_ok=True)
        path = os.path.join(folder, "%04d-%s.json" % (self.count, re.sub(r"[^\w.-]+", "_", name)))
        with open(path, "w", encoding="utf-8") as f:
            f.write(document if isinstance(document, str) else json.dumps(document, indent=2))
        return path


LOADER_ERROR = re.compile(r"^cranebench: error: (?P<file>.+?):(?P<pointer>/[^ ]*): (?P<reason>.+)$")


def same_place(a, b):
    """One pointer is the other or lies below it."""
    return a == b or b.startswith(a.rstrip("/") + "/") or a.startswith(b.rstrip("/") + "/")


def describe(name, expected, schema, loader):
    return ("%s\n    expected: %s\n    schema:   %s%s\n    loader:   %s%s" % (
        name, expected,
        "accepted" if schema[0] else "refused", "" if schema[0] else " at " + schema[1],
        "accepted" if loader[0] else "refused", ": " + loader[1] if loader[1] else ""))


def compare(name, kind, text, path, loader, schemas, expected):
    """(ok, message); expected: "accepted", "refused" (both, at the same place), "loader-only"
    (the schema accepts, the loader refuses) or "agree" (the same verdict)."""
    schema_verdict = schemas.verdict(kind, text)
    loader_verdict = loader.verdict(path, kind)
    if expected == "agree":
        ok = schema_verdict[0] == loader_verdict[0]
    elif expected == "loader-only":
        ok = schema_verdict[0] and not loader_verdict[0]
    else:
        ok = schema_verdict[0] == loader_verdict[0] == (expected == "accepted")
    reason = ""
    if ok and not loader_verdict[0]:
        # Every refusal names the file, the JSON pointer and the reason.
        m = LOADER_ERROR.match(loader_verdict[1])
        ok = m is not None and (m.group("file") == "--set" or os.path.exists(m.group("file")))
        reason = "" if ok else " (the loader's error does not name an existing file and a pointer)"
        if ok and not schema_verdict[0] and expected != "agree":
            schema_pointer = schema_verdict[1].split(": ", 1)[0]
            ok = same_place(schema_pointer, m.group("pointer"))
            reason = "" if ok else " (the two errors point at different places)"
    return ok, describe(name, expected + reason, schema_verdict, loader_verdict)


def compare_all(report, jobs, loader, schemas):
    """Runs compare on (name, kind, text, path, expected) jobs, two at a time; records in order."""
    with ThreadPoolExecutor(max_workers=2) as pool:
        results = list(pool.map(lambda j: compare(j[0], j[1], j[2], j[3], loader, schemas, j[4]),
                                jobs))
    for ok, message in results:
        if report.verbose:
            print(("ok:   " if ok else "FAIL: ") + message)
        report.check(ok, message)


# ---------------------------------------------------------------------------------------------
# 1. The schemas themselves

def refs_in(node):
    if isinstance(node, dict):
        for key, value in node.items():
            if key == "$ref":
                yield value
            else:
                yield from refs_in(value)
    elif isinstance(node, list):
        for value in node:
            yield from refs_in(value)


def check_bundled(report, schemas):
    """Every $ref stays inside its file, and each copy of another schema's part is that part."""
    for kind, doc in schemas.documents.items():
        for ref in refs_in(doc):
            report.check(ref.startswith("#"), "%s: $ref %r leaves the file: a validator or an "
                         "editor given this schema alone would look for it on the network "
                         "(copy the part under $defs, see BUNDLED)" % (SCHEMAS[kind], ref))
    for (kind, ref), (source_kind, place) in BUNDLED.items():
        copy = schemas.documents[kind]
        for token in ref.partition("#")[2].split("/")[1:]:
            copy = copy.get(token, {}) if isinstance(copy, dict) else {}
        original = schemas.documents[source_kind]
        for token in place.split("/")[1:]:
            original = original[token]
        if not place:
            original = {k: v for k, v in original.items() if k not in ("$schema", "$id")}
        report.check(copy == original, "%s %s is not a copy of %s %s (without $schema and $id): "
                     "copy it again" % (SCHEMAS[kind], ref, SCHEMAS[source_kind], place or "/"))


# Objects whose member names are not a fixed list, each with why: their extra members must match a
# closed schema (itself additionalProperties false), and the names are restricted elsewhere.
OPEN_OBJECTS = {
    # A law library's gain fields are its own: the tune schema's allOf gives the built-in laws'
    # keys per law (and when no law is named), and a field key's shape for a library's.
    ("tune", "/keys"),
}


def check_schemas_themselves(report, schemas):
    check_bundled(report, schemas)
    for kind, doc in schemas.documents.items():
        try:
            Draft202012Validator.check_schema(doc)
            report.check(True, "")
        except jsonschema.exceptions.SchemaError as e:
            report.check(False, "%s: not a valid Draft 2020-12 schema: %s" % (SCHEMAS[kind], e))
        report.check(doc.get("$schema") == "https://json-schema.org/draft/2020-12/schema",
                     "%s: $schema is not Draft 2020-12" % SCHEMAS[kind])
        for place in places(schemas, kind):
            extra = place.schema.get("additionalProperties")
            open_by_design = (kind, place.path) in OPEN_OBJECTS and isinstance(extra, dict) and \
                extra.get("additionalProperties") is False
            report.check(extra is False or open_by_design,
                         "%s: the object at %s does not set additionalProperties false"
                         % (SCHEMAS[kind], place.path or "/"))
            for key, prop in place.schema.get("properties", {}).items():
                _, resolved = schemas.resolve(place.kind, prop)
                types = types_of(prop) + types_of(resolved)
                items = schemas.resolve(place.kind, resolved.get("items", {}))[1]
                numeric = "number" in types or ("array" in types and "number" in types_of(items))
                text = prop.get("description", "") + " " + resolved.get("description", "")
                report.check(not numeric or "[" in text,
                             "%s: %s/%s is a number without a [unit] in its description: %r"
                             % (SCHEMAS[kind], place.path, key, text))


# ---------------------------------------------------------------------------------------------
# 2. and 3. Shipped files and the corpus

def kind_of(path):
    """The kind of the nearest enclosing folder that names one (tune/fair/x.json is a tune file)."""
    folder = os.path.dirname(path)
    while folder and os.path.basename(folder) not in ("", "scenarios", "corpus"):
        if os.path.basename(folder) in FOLDER_KINDS:
            return FOLDER_KINDS[os.path.basename(folder)]
        folder = os.path.dirname(folder)
    return "scenario"


def json_files(folder, recursive=False):
    out = []
    for root, dirs, files in os.walk(folder):
        dirs.sort()
        out += [os.path.join(root, f) for f in sorted(files) if f.endswith(".json")]
        if not recursive:
            break
    return out


def read_text(path):
    with open(path, encoding="utf-8", errors="surrogateescape") as f:
        return f.read()


def check_shipped(report, schemas, loader, source_dir):
    scenario_dir = os.path.join(source_dir, "scenarios")
    files = []
    for folder in (scenario_dir, os.path.join(scenario_dir, "examples"),
                   os.path.join(scenario_dir, "gains"), os.path.join(scenario_dir, "tune"),
                   os.path.join(scenario_dir, "tune", "fair"), os.path.join(scenario_dir, "sweeps")):
        found = [f for f in json_files(folder) if not f.endswith(".schema.json")]
        report.check(found, "no shipped *.json file in %s" % folder)
        files += found
    compare_all(report, [(os.path.relpath(path, source_dir) + " (shipped, as written)",
                          kind_of(path), read_text(path), path, "accepted") for path in files],
                loader, schemas)
    # Tune and sweep files have no --print-resolved form.
    check_resolved(report, schemas, loader,
                   [f for f in files if kind_of(f) not in ("tune", "sweep")], source_dir)
    return len(files)


def check_resolved(report, schemas, loader, files, source_dir):
    """Each shipped file as the loader resolves it: the resolved scenario (no `extends` left)
    under the scenario schema and its resolved gain set under the gain-set schema; a gain set's
    resolved document under the gain-set schema."""
    for path, doc in zip(files, loader.resolved(files)):
        name = os.path.relpath(path, source_dir) + " (shipped, resolved)"
        kind = kind_of(path)
        if not report.check(doc.get("file") == path and doc.get("kind") == kind,
                            "%s: validate --print-resolved printed file %r, kind %r; expected %r, "
                            "%r" % (name, doc.get("file"), doc.get("kind"), path, kind)):
            continue
        parts = ([("scenario", "scenario", doc.get("scenario"))] if kind == "scenario" else [])
        parts.append(("gain-set", "gains", doc.get("gains")))
        for part_kind, member, instance in parts:
            where = "%s: member %r" % (name, member)
            if not report.check(isinstance(instance, dict), "%s is not an object" % where):
                continue
            report.check("extends" not in instance,
                         "%s still has an 'extends' member: not resolved" % where)
            accepted, error = schemas.verdict(part_kind, json.dumps(instance))
            report.check(accepted, "%s: the resolved document is refused by %s at %s\n"
                         "    resolved: %s" % (where, SCHEMAS[part_kind], error,
                                               json.dumps(instance)[:2000]))
            if report.verbose:
                print(("ok:   " if accepted else "FAIL: ") + where + " under " + SCHEMAS[part_kind])


def check_corpus(report, schemas, loader, corpus_dir, source_dir):
    counts = {}
    jobs = []
    for expected in ("accepted", "refused", "loader-only"):
        files = json_files(os.path.join(corpus_dir, expected), recursive=True)
        counts[expected] = len(files)
        for path in files:
            jobs.append((os.path.relpath(path, source_dir), kind_of(path), read_text(path), path,
                         expected))
    compare_all(report, jobs, loader, schemas)
    report.check(counts["accepted"] >= 50 and counts["refused"] >= 50,
                 "the corpus needs at least 50 accepted and 50 refused files, has %(accepted)d and "
                 "%(refused)d" % counts)
    return counts


# ---------------------------------------------------------------------------------------------
# 4. Cases generated from the schemas

class Generator:
    """Minimal documents around each property, like tests/scenarios/test_scenario_schema.cpp."""

    def __init__(self, schemas, kind):
        self.schemas, self.kind = schemas, kind
        root = schemas.documents[kind]
        self.without_parents = schemas.resolve(kind, root["else"])[1] if "else" in root else {}
        # The ship model each ship key belongs to: the "if model is not M then no M keys" rules.
        self.model_of = {}
        ship = root.get("properties", {}).get("ship", {})
        for rule in ship.get("allOf", []):
            other = rule.get("if", {}).get("properties", {}).get("model", {}).get("not", {})
            if "const" in other and "$ref" in rule.get("then", {}):
                for key in schemas.resolve(kind, rule["then"])[1]["properties"]:
                    self.model_of[key] = other["const"]

    def value(self, place, key):
        """The property's default, else its first example, else (an object) its required members."""
        prop = place.schema["properties"][key]
        kind, resolved = self.schemas.resolve(place.kind, prop)
        for annotation in ("default", "examples"):
            for source in (prop, resolved):
                if annotation in source:
                    return source["default"] if annotation == "default" else source["examples"][0]
        if "properties" in resolved:
            return self.minimal(Place(kind, place.path + "/" + key, resolved))
        raise KeyError("%s: %s/%s has neither a default nor an example"
                       % (SCHEMAS[self.kind], place.path, key))

    def required(self, place):
        names = list(place.schema.get("required", []))
        node = self.without_parents
        for token in [t for t in place.path.split("/") if t]:
            node = node.get("properties", {}).get(token, {})
        return names + [n for n in node.get("required", []) if n not in names]

    def minimal(self, place):
        return {key: self.value(place, key) for key in self.required(place)}

    def context(self, place):
        """A document holding the object at `place`, each object on the way with its required
        members (and the ship with the model of a ship key on the way): (document, object)."""
        doc = {}
        node, path = doc, ""
        tokens = [t for t in place.path.split("/") if t]
        i = 0
        while i < len(tokens):
            key = tokens[i]
            in_array = i + 1 < len(tokens) and tokens[i + 1] == "*"
            if path == "/ship" and key in self.model_of:
                node["model"] = self.model_of[key]
            path += "/" + key + ("/*" if in_array else "")
            child = self.minimal(self.place_at(path))
            node[key] = [child] if in_array else child
            node = child
            i += 2 if in_array else 1
        return doc, node

    def place_at(self, path):
        for place in places(self.schemas, self.kind):
            if place.path == path:
                return place
        return None

    def cases(self):
        """(name, document): each property at its default/example and at null, and an unknown
        key (1 and null) in each object."""
        out = []
        for place in places(self.schemas, self.kind):
            for key in place.schema.get("properties", {}):
                for label, value in (("default", None), ("null", "null")):
                    doc, node = self.context(place)
                    if place.path == "/ship" and key in self.model_of:
                        node["model"] = self.model_of[key]
                    node[key] = self.value(place, key) if value is None else None
                    out.append(("%s%s/%s=%s" % (self.kind, place.path, key, label), doc))
            for value in (1, None):
                doc, node = self.context(place)
                node["zz_not_a_key"] = value
                out.append(("%s%s/zz_not_a_key=%s" % (self.kind, place.path, json.dumps(value)),
                            doc))
        return out


def check_generated(report, schemas, loader):
    jobs = []
    for kind in ("scenario", "gain-set"):
        for name, doc in Generator(schemas, kind).cases():
            text = json.dumps(doc, indent=2)
            jobs.append((name, kind, text, loader.write(kind, text, name), "agree"))
    # The harmonics of a channel: at most 10000 components (each costs a sine per sample).
    for count in (10000, 10001):
        doc = {"ship": {"model": "harmonics",
                        "heave_m": {"harmonics": [{"amplitude": 0, "frequency_hz": 1}] * count}}}
        name = "scenario/ship/heave_m/harmonics with %d components" % count
        text = json.dumps(doc)
        jobs.append((name, "scenario", text, loader.write("scenario", text, name), "agree"))
    compare_all(report, jobs, loader, schemas)
    return len(jobs)


# ---------------------------------------------------------------------------------------------
# 5. The README key tables

MARKER = re.compile(r"^<!-- schema: (?P<kind>scenario|gain-set|tune|sweep)(?P<places>( /\S*)+) -->$")
NO_VALUE = ("—", "none", "see below")


def readme_tables(lines, start, end):
    """The tables between two headings: (line number, marker or None, header cells, rows)."""
    tables = []
    i = start
    while i < end:
        if lines[i].startswith("|") and i + 1 < end and re.match(r"^\|[-| :]+\|$", lines[i + 1]):
            j = i - 1
            while j > start and not lines[j].strip():
                j -= 1
            marker = MARKER.match(lines[j].strip())
            first_line = i + 1
            header = [c.strip() for c in lines[i].strip().strip("|").split("|")]
            rows = []
            i += 2
            while i < end and lines[i].startswith("|"):
                cells = re.split(r"(?<!\\)\|", lines[i].strip().strip("|"))  # not at "\\|"
                rows.append((i + 1, [c.strip() for c in cells]))
                i += 1
            tables.append((first_line, marker, header, rows))
        else:
            i += 1
    return tables


def same_value(a, b):
    """JSON equality: 1 == 1.0, but true is not 1."""
    if isinstance(a, bool) or isinstance(b, bool):
        return a is b
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(same_value(x, y) for x, y in zip(a, b))
    return a == b


def table_value(text):
    """A default cell as a JSON value, or None when it states none ("—", "see below", prose)."""
    text = text.strip().strip("`").replace("−", "-")
    try:
        return parse_strict(text)
    except ValueError:
        pass
    if text in ("zeros", "all 0 (none)"):
        return "zeros"
    return None


def default_disagreement(schemas, place, key, text):
    """None when the README's default cell `text` states no value or the schema's default;
    else the schema's default, as text."""
    prop = place.schema["properties"][key]
    _, resolved = schemas.resolve(place.kind, prop)
    has = "default" in prop or "default" in resolved
    schema_default = prop.get("default", resolved.get("default"))
    stated = table_value(text)
    if stated is None:  # "—", "see below", "absent = no limit", "0.5 / Tp": no value
        return None
    if stated == "zeros":
        # A list of zeros, or an object whose members all default to 0.
        members = resolved.get("properties", {})
        ok = (has and isinstance(schema_default, list)
              and all(same_value(v, 0) for v in schema_default)) or (
                  not has and members
                  and all(same_value(m.get("default"), 0) for m in members.values()))
    else:
        ok = has and same_value(schema_default, stated)
    return None if ok else (json.dumps(schema_default) if has else "none")


def row_defaults(cells, default_column, count):
    """The default cell of a row, split per key when a row lists several keys ("0.3, 0")."""
    if default_column is None or default_column >= len(cells):
        return [None] * count
    cell = cells[default_column]
    parts = re.split(r",\s*(?![^\[]*\])", cell) if count > 1 else [cell]  # not inside [...]
    return parts if len(parts) == count else [cell] * count


def check_readme(report, schemas, readme_path, titles, kinds):
    """The key tables under the headings `titles` of one README, for the schemas `kinds`."""
    with open(readme_path, encoding="utf-8") as f:
        lines = f.read().split("\n")
    headings = [i for i, line in enumerate(lines) if line.startswith("## ")]
    sections = {}
    for n, i in enumerate(headings):
        end = headings[n + 1] if n + 1 < len(headings) else len(lines)
        sections[lines[i][3:].strip()] = (i, end)
    seen = {kind: {} for kind in SCHEMAS}  # kind -> place -> the keys the tables list there
    all_places = {kind: {p.path or "/": p for p in places(schemas, kind)} for kind in SCHEMAS}
    for title in titles:
        if not report.check(title in sections, "%s: no section '## %s'" % (readme_path, title)):
            continue
        for line, marker, header, rows in readme_tables(lines, *sections[title]):
            where = "%s:%d" % (readme_path, line)
            if not report.check(marker is not None, "%s: a key table without a "
                                "'<!-- schema: DOCUMENT /place -->' line above it" % where):
                continue
            kind = marker.group("kind")
            targets = []
            for t in marker.group("places").split():
                if report.check(t in all_places[kind],
                                "%s: %s has no object at %s" % (where, SCHEMAS[kind], t)):
                    targets.append(t)
            default_column = header.index("default") if "default" in header else None
            for row_line, cells in rows:
                at = "%s:%d" % (readme_path, row_line)
                keys = re.findall(r"`([^`]+)`", cells[0])
                report.check(keys and re.sub(r"`[^`]+`|[ ,]", "", cells[0]) == "",
                             "%s: the key cell %r is not a list of `keys`" % (at, cells[0]))
                for key, text in zip(keys, row_defaults(cells, default_column, len(keys))):
                    owners = [t for t in targets
                              if key in all_places[kind][t].schema.get("properties", {})]
                    report.check(owners, "%s: README key `%s` is not a property of %s at %s"
                                 % (at, key, SCHEMAS[kind], " or ".join(targets)))
                    for t in owners:
                        seen[kind].setdefault(t, set()).add(key)
                        wrong = text and default_disagreement(schemas, all_places[kind][t], key,
                                                              text)
                        report.check(not wrong, "%s: README default of `%s` at %s is %s, the "
                                     "schema's is %s" % (at, key, t, text and text.strip(), wrong))
    for kind in kinds:
        for path, place in all_places[kind].items():
            for key in place.schema.get("properties", {}):
                report.check(key in seen[kind].get(path, set()),
                             "%s: %s property %s/%s is in no README key table"
                             % (readme_path, SCHEMAS[kind], "" if path == "/" else path, key))


# ---------------------------------------------------------------------------------------------

def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--binary", required=True, help="the cranebench binary")
    parser.add_argument("--source-dir", required=True, help="the repository (scenarios/, tests/)")
    parser.add_argument("--verbose", action="store_true",
                        help="print both verdicts of every document, not only the failures")
    args = parser.parse_args()
    source_dir = os.path.abspath(args.source_dir)
    scenario_dir = os.path.join(source_dir, "scenarios")
    report = Report(args.verbose)
    schemas = Schemas(scenario_dir)
    with tempfile.TemporaryDirectory(prefix="cranebench_schema_") as work:
        # The ship record the schema's table example names ("record.csv"), covering the default
        # 100 s: t [s], roll, pitch [deg].
        with open(os.path.join(work, "record.csv"), "w") as f:
            f.write("t,roll,pitch\n")
            f.writelines("%g,%g,0\n" % (0.05 * i, 2 * math.sin(0.04 * i)) for i in range(2101))
        loader = Loader(os.path.abspath(args.binary), work)
        check_schemas_themselves(report, schemas)
        shipped = check_shipped(report, schemas, loader, source_dir)
        corpus = os.path.join(source_dir, "tests", "schema", "corpus")
        counts = check_corpus(report, schemas, loader, corpus, source_dir)
        generated = check_generated(report, schemas, loader)
    check_readme(report, schemas, os.path.join(scenario_dir, "README.md"),
                 ("Scenario keys", "Gain-set keys"), ("scenario", "gain-set"))
    check_readme(report, schemas, os.path.join(scenario_dir, "README.md"), ("Tune files",),
                 ("tune",))
    check_readme(report, schemas, os.path.join(scenario_dir, "sweeps", "README.md"),
                 ("Sweep file",), ("sweep",))
    for message in report.failures:
        print("FAIL: " + message)
    print("schemas checked with jsonschema %s (Draft 2020-12): %d shipped files (as written and "
          "resolved), "
          "corpus %d accepted, %d refused, %d loader-only, %d generated cases"
          % (importlib.metadata.version("jsonschema"), shipped,
             counts["accepted"], counts["refused"], counts["loader-only"], generated))
    print("%d passed, %d failed" % (report.passed, len(report.failures)))
    return 0 if not report.failures else 1


if __name__ == "__main__":
    sys.exit(main())
