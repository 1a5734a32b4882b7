"""Shared pieces of the report generators in tools/ (make_report.py, rig_effects_report.py).

- resolve(): scenarios and gain sets as the binary resolves them (`cranebench validate FILE...
  --print-resolved`: extends, --set and the gain set applied). Nothing in Python resolves
  `extends`.
- Defaults: what a key absent from a resolved document means, read from the `default` of
  scenarios/scenario.schema.json and scenarios/gain-set.schema.json (tests/schema checks the
  schemas against the loader).
- Templates: the fixed text of a report, in a template file of named snippets filled with
  string.Template (format below).
- Figures: the fixed colour of each law, the way every figure is written (deterministic PNG bytes)
  and the path a figure's footer names.

Standard library only; the scripts put python/ (cranebench_results) on sys.path themselves.
"""
import json
import os
import string
import subprocess

TOOLS_DIR = os.path.dirname(os.path.abspath(__file__))
SOURCE_DIR = os.path.dirname(TOOLS_DIR)
TEMPLATE_DIR = os.path.join(TOOLS_DIR, "templates")
SCHEMAS = {"scenario": os.path.join(SOURCE_DIR, "scenarios", "scenario.schema.json"),
           "gain-set": os.path.join(SOURCE_DIR, "scenarios", "gain-set.schema.json")}


# The paper's claim for the harsh conditions (its Fig. 5 and the discussion of it): the time after
# which each law has suppressed the swing [s]. Figures of the paper, not results of this project;
# the templates name them ${paper_...}. Zhu-Khayati's ASMC: "in between".
PAPER_SUPPRESSION_S = {"proposed-asmc": 6.0, "ngo-hong-smc": 16.0}


# Fixed colours per controller, and their order in legends and panels, in every figure (the
# paper's Fig. 5 text calls the proposed law blue, [49] red). Other names take FALLBACK_COLOURS.
CONTROLLER_STYLE = {
    "proposed-asmc": {"color": "#1f4fbf", "order": 0},
    "zhu-khayati-asmc": {"color": "#d62728", "order": 1},
    "ngo-hong-smc": {"color": "#2ca02c", "order": 2},
    "passive": {"color": "#7f7f7f", "order": 3},
}
FALLBACK_COLOURS = ["#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22", "#ff7f0e"]


class ReportError(Exception):
    """A report cannot be made: the message names the file or the command and what is wrong."""


# ---------------------------------------------------------------------------------------------
# The binary's resolved documents


def resolve(cranebench, files, sets=()):
    """One dict per file, as `cranebench validate FILE... --set S... --print-resolved` prints it:
    {"file", "kind": "scenario", "name", "scenario", "gains"} or {"file", "kind": "gain-set",
    "name", "gains"}. `files` are paths or shipped names (as for `cranebench run`)."""
    command = [cranebench, "validate", *files, "--print-resolved"]
    for s in sets:
        command += ["--set", s]
    try:
        r = subprocess.run(command, capture_output=True, text=True, timeout=120)
    except OSError as e:
        raise ReportError(f"cannot run {cranebench}: {e}") from None
    if r.returncode != 0:
        raise ReportError(f"{' '.join(command)} exited {r.returncode}: {r.stderr.strip()}")
    docs = [json.loads(line) for line in r.stdout.splitlines() if line.strip()]
    if len(docs) != len(files):
        raise ReportError(f"{' '.join(command)}: {len(docs)} resolved documents for "
                          f"{len(files)} files")
    return docs


def read_resolved(path):
    """A file holding one line of `cranebench validate ... --print-resolved` (as
    scripts/rig_effects.sh writes OUT/<variant>/resolved.json)."""
    try:
        with open(path, encoding="utf-8") as f:
            lines = [line for line in f.read().splitlines() if line.strip()]
    except OSError as e:
        raise ReportError(f"{path}: {e.strerror} (the output of `cranebench validate "
                          "--print-resolved`, which scripts/rig_effects.sh writes)") from None
    if len(lines) != 1:
        raise ReportError(f"{path}: expected one line of `cranebench validate --print-resolved`, "
                          f"has {len(lines)}")
    doc = json.loads(lines[0])
    if not isinstance(doc, dict) or "kind" not in doc or "gains" not in doc:
        raise ReportError(f"{path}: not the output of `cranebench validate --print-resolved`")
    return doc


# ---------------------------------------------------------------------------------------------
# Defaults of absent keys


class Defaults:
    """get(doc, "/plant/gravity_mps2"): the value in a resolved document, or the schema's
    default when the document does not set it (the loader's default: tests/schema)."""

    def __init__(self, kind):
        self.kind = kind
        with open(SCHEMAS[kind], encoding="utf-8") as f:
            self.schema = json.load(f)

    def _follow(self, node):
        while isinstance(node, dict) and "$ref" in node and node["$ref"].startswith("#/"):
            target = self.schema
            for token in node["$ref"][2:].split("/"):
                target = target[token]
            node = {**target, **{k: v for k, v in node.items() if k != "$ref"}}
        return node

    def default(self, pointer):
        node = self.schema
        for token in [t for t in pointer.split("/") if t]:
            node = self._follow(node).get("properties", {}).get(token)
            if node is None:
                raise ReportError(f"{SCHEMAS[self.kind]}: no property {pointer}")
        node = self._follow(node)
        if "default" not in node:
            raise ReportError(f"{SCHEMAS[self.kind]}: {pointer} has no default")
        return node["default"]

    def get(self, doc, pointer):
        node = doc
        for token in [t for t in pointer.split("/") if t]:
            if not isinstance(node, dict) or node.get(token) is None:
                return self.default(pointer)
            node = node[token]
        return node


# ---------------------------------------------------------------------------------------------
# Templates


class Templates:
    """A template file: named snippets, each filled with string.Template ($name, ${name}, $$).

    Format: a line `@@ NAME` starts the snippet NAME, which runs to the next `@@` line or the
    end of the file; its text is its lines without the last line break. Lines starting with
    `%%` are comments (where a fixed figure comes from, e.g. the paper) and are left out.
    fill() requires every placeholder of the snippet, and no other value: a value the text does
    not use is a mistake in the script or the template."""

    def __init__(self, name):
        self.path = os.path.join(TEMPLATE_DIR, name)
        self.snippets = {}
        current, body = None, []
        with open(self.path, encoding="utf-8") as f:
            lines = f.read().splitlines(keepends=True)
        for number, line in enumerate(lines, 1):
            if line.startswith("%%"):
                continue
            if line.startswith("@@"):
                self._finish(current, body)
                current, body = line[2:].strip(), []
                if not current.isidentifier() or current in self.snippets:
                    raise ReportError(f"{self.path}:{number}: bad or repeated snippet name "
                                      f"{current!r}")
                continue
            if current is None:
                if line.strip():
                    raise ReportError(f"{self.path}:{number}: text before the first '@@ NAME'")
                continue
            body.append(line)
        self._finish(current, body)

    def _finish(self, name, body):
        if name is None:
            return
        text = "".join(body)
        self.snippets[name] = string.Template(text[:-1] if text.endswith("\n") else text)

    def fill(self, name, **values):
        if name not in self.snippets:
            raise ReportError(f"{self.path}: no snippet '{name}'")
        template = self.snippets[name]
        wanted = set(template.get_identifiers())
        missing, unused = wanted - set(values), set(values) - wanted
        if missing or unused:
            raise ReportError(f"{self.path}: snippet '{name}': "
                              + "; ".join(p for p in (
                                  f"no value for {', '.join(sorted(missing))}" if missing else "",
                                  f"unused values {', '.join(sorted(unused))}" if unused else "")
                                  if p))
        for key, value in values.items():
            if not isinstance(value, str):
                raise ReportError(f"{self.path}: snippet '{name}': ${key} is a "
                                  f"{type(value).__name__}, not text (format it in the script)")
        return template.substitute(values)


# ---------------------------------------------------------------------------------------------
# Figures


def controller_order(name):
    """Sort key of a controller: the laws in CONTROLLER_STYLE's order, then the others by name."""
    return (CONTROLLER_STYLE.get(name, {"order": 99})["order"], name)


def controller_colours(names):
    """{name: colour} for the controllers `names`: the fixed colour of a known law, the next of
    FALLBACK_COLOURS (in controller_order) for any other."""
    spare = iter(FALLBACK_COLOURS * 4)
    return {n: CONTROLLER_STYLE[n]["color"] if n in CONTROLLER_STYLE else next(spare)
            for n in sorted(dict.fromkeys(names), key=controller_order)}


def display_path(path):
    """A path as a figure's footer names it: relative to the working directory when it lies
    inside it, else absolute (never a chain of '..')."""
    absolute = os.path.abspath(path)
    here = os.getcwd()
    if absolute == here or absolute.startswith(here.rstrip(os.sep) + os.sep):
        return os.path.relpath(absolute, here)
    return absolute


def save_figure(fig, path, dpi):
    """Writes a matplotlib figure as a PNG whose bytes depend only on the figure: no
    'Software' (matplotlib version) text chunk, no date. Atomic (a temporary file renamed), the
    folder created. Raises ReportError naming the file when it cannot be written."""
    folder = os.path.dirname(path) or "."
    tmp = os.path.join(folder, "." + os.path.basename(path) + ".tmp")
    try:
        os.makedirs(folder, exist_ok=True)
        fig.savefig(tmp, dpi=dpi, format="png", metadata={"Software": None})
        os.replace(tmp, path)
    except OSError as e:
        raise ReportError(f"{path}: cannot write the figure: {e.strerror}") from None
