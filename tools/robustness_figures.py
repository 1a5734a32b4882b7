#!/usr/bin/python3
"""Robustness maps and Pareto figures from cranebench outputs (never from separate simulations).

    /usr/bin/python3 tools/robustness_figures.py map SWEEP_DIR [--metric NAME] [--x AXIS] [--y AXIS]
        [--facet DIM] [--aggregate median|mean|min|max] [--controllers LIST] [--vmin V] [--vmax V]
        [--colour-scale linear|log] [--allow-incomplete] [--no-values] [--out FILE.png]
        [--dump FILE.json|-] [--dpi N]
    /usr/bin/python3 tools/robustness_figures.py pareto --input LABEL=DIR [--input LABEL=DIR ...]
        --out FILE.png [--metric NAME] [--chattering NAME] [--per run|input] [--controllers LIST]
        [--x-scale auto|linear|log] [--dump FILE.json|-] [--dpi N]

map: one heat map per law, side by side, of a metric (default w0.t_red_0.02rad_s, the
swing-reduction time to 0.02 rad of the window from t = 0) over two dimensions of a sweep (--x,
--y: grid axes of its plan, or `base` when it has several bases), all on one colour scale. The
axis values are the plan's (sweep.json). Every other dimension (the other grid axes, the bases,
the repetitions of the random axes) is either one row of panels per value (--facet DIM) or
aggregated: a cell is the --aggregate statistic (median by default) over the runs that fall in
it, failed runs left out, a "never" counted as longer than any time (so a median is "never" when
half the runs or more never settle); the figure says which. Cells are marked when their runs
failed (solver error, divergence: status not ok), never fell below the threshold (null metric),
are still missing (an incomplete sweep, with --allow-incomplete), or hold no point of the sweep
(e.g. a zipped sweep), and the legend explains each mark.

pareto: swing-reduction time (--metric) against chattering (--chattering, default
chattering_ux+uy_N_per_s = chattering_ux_N_per_s + chattering_uy_N_per_s, the total variation
per second of both force commands) for labelled inputs (each a `cranebench run` or
`cranebench sweep` output folder, or a metrics file; the folders given with one label are pooled,
e.g. one run folder per law): one colour per law, one marker per label,
and each law's Pareto front (the points no other point of the law beats on both, lower being
better) drawn as a staircase. --per run (default) draws one marker per run, --per input the
medians over the runs of each (label, law). Runs that never settle sit on a "never" band at the
top and are not on a front; failed runs are counted, not drawn.

--dump writes the data a figure draws as JSON (the tests read it). Both PNGs are deterministic:
the same inputs (and working directory, which the footer's relative path depends on) give the
same bytes. Reads the metrics through python/cranebench_results, hence Debian's /usr/bin/python3
(python3-matplotlib, python3-numpy, python3-h5py).

Exit status: 0 figure written, 2 bad input (not a sweep output folder, unknown axis, metric or
controller, an incomplete sweep without --allow-incomplete, a file that cannot be written).
"""
import argparse
import json
import math
import os
import statistics
import sys
import textwrap

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir, "python"))
try:
    from cranebench_results import ResultsError, metric_unit, read_metrics  # noqa: E402
except ImportError as e:  # an environment problem, not an input problem
    sys.stderr.write(f"robustness_figures.py: {e}; run it with Debian's /usr/bin/python3 "
                     "(python3-numpy, python3-h5py, python3-matplotlib)\n")
    sys.exit(2)

from reportlib import (ReportError, controller_colours, controller_order,  # noqa: E402
                       display_path, save_figure)

PROG = "robustness_figures.py"
DEFAULT_METRIC = "w0.t_red_0.02rad_s"
# A metric the outputs do not hold but the figures can compute from two that they do.
DERIVED_METRICS = {"chattering_ux+uy_N_per_s": ("chattering_ux_N_per_s", "chattering_uy_N_per_s")}
DEFAULT_CHATTERING = "chattering_ux+uy_N_per_s"
AGGREGATES = ("median", "mean", "min", "max")
BASE_DIM = "base"  # the bases of a sweep, as a dimension (an axis of that name takes precedence)
NEVER = math.inf   # a null metric of an ok run: "never" (t_red) or not applicable
PARTIAL_COLOUR = "#e8000b"  # the outline of a cell with some failed, never or missing runs
LABEL_MARKERS = ["o", "s", "^", "D", "v", "P", "X", "*", "<", ">", "h", "p"]

# Cell marks of the map: fill, hatch, text, legend.
MARKS = {
    "failed": dict(face="#3a3a3a", hatch=None, text="× failed", text_colour="white",
                   legend="failed: every run of the cell failed (solver error, divergence)"),
    "never": dict(face="#ffffff", hatch="////", text="never", text_colour="#7a1f1f",
                  legend="never: the metric is null (t_red: the swing never stayed below the "
                         "threshold)"),
    "missing": dict(face="#fff6cc", hatch="..", text="missing", text_colour="#6b5400",
                    legend="missing: the point has not finished (incomplete sweep)"),
    "absent": dict(face="#eeeeee", hatch=None, text="", text_colour="black",
                   legend="no point of the sweep"),
}


def m_hatched(state):
    return bool(MARKS.get(state, {}).get("hatch"))


def fail(message):
    sys.stderr.write(f"{PROG}: error: {message}\n")
    sys.exit(2)


def pyplot():
    """matplotlib with the headless Agg backend, imported once the inputs have been read, so a bad
    input or --help neither waits for nor needs it."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as e:  # an environment problem, not an input problem
        fail(f"{e}; run it with Debian's /usr/bin/python3 (python3-matplotlib)")
    return plt


# ---------------------------------------------------------------------------------------------
# Metrics


def metric_label(name):
    """'w0.t_red_0.02rad_s' -> 't_red(0.02 rad), window w0 [s]'; other names with their unit."""
    window, rest = name.split(".", 1) if name.startswith("w") and "." in name else ("", name)
    unit = metric_unit(name)
    text = rest
    if rest.startswith("t_red_") and rest.endswith("_s"):
        level = rest[len("t_red_"):-len("_s")]
        signal = ""
        for s in ("delta_", "theta_"):
            if level.startswith(s):
                signal, level = s[:-1] + " ", level[len(s):]
        level = level.replace("rad", " rad").replace("pct", " % of the peak")
        text = f"t_red({signal}{level})"
    elif unit:
        text = rest[:-(len(unit.replace("/", "_per_")) + 1)]
    return (text + (f", window {window}" if window else "") + (f" [{unit}]" if unit else ""))


def check_metric(name, table, option):
    """Refuses a metric the file does not hold (nor can be derived from it)."""
    needed = DERIVED_METRICS.get(name, (name,))
    if not all(n in table.metric_names for n in needed):
        fail(f"{option} {name}: {table.path} has no such metric; metrics: "
             f"{', '.join(table.metric_names + list(DERIVED_METRICS))}")


def metric_value(record, name):
    """The metric of a run: a float, NEVER for null. Only for runs whose status is ok."""
    parts = DERIVED_METRICS.get(name)
    values = [record["metrics"].get(n) for n in (parts or (name,))]
    if any(v is None for v in values):
        return NEVER
    return float(sum(values))


def aggregate(values, how):
    """The statistic of a cell's values. NEVER is infinite, so it counts as longer than any
    time: a median is NEVER when a middle value is, a mean or max as soon as one value is."""
    return {"median": statistics.median, "mean": statistics.fmean, "min": min,
            "max": max}[how](values)


def read_table(path, what):
    try:
        return read_metrics(path)
    except ResultsError as e:
        fail(f"{e} ({what})")


def parse_controllers(text, known, where):
    if text is None:
        return known
    chosen = [c.strip() for c in text.split(",") if c.strip()]
    unknown = [c for c in chosen if c not in known]
    if unknown or not chosen:
        fail(f"--controllers {text}: {where} has no controller {', '.join(unknown) or '(empty)'}; "
             f"controllers: {', '.join(known)}")
    return chosen


def value_text(v):
    """An axis value as a tick label: numbers to 4 digits, lists of them in brackets, strings as
    they are, anything else as compact JSON."""
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        return f"{v:.4g}"
    if isinstance(v, str):
        return v
    if isinstance(v, list):
        return "[" + ",".join(value_text(e) for e in v) + "]"
    return json.dumps(v, separators=(",", ":"))


def key_of(v):
    return json.dumps(v, sort_keys=True)


def number_text(v):
    return f"{v:.3g}" if abs(v) < 1000 else f"{v:.0f}"


def json_number(v):
    return None if v == NEVER else v


def write_dump(path, doc):
    text = json.dumps(doc, indent=1, ensure_ascii=False) + "\n"
    if path == "-":
        sys.stdout.write(text)
        return
    try:
        with open(path, "w", encoding="utf-8") as f:
            f.write(text)
    except OSError as e:
        fail(f"{path}: cannot write the dump: {e.strerror}")


def footer(fig, text, height_in):
    fig.text(0.01, 0.08 / height_in, text, ha="left", va="bottom", fontsize=6.5, color="0.35")


def write_png(fig, path, dpi, dump):
    """Writes the figure and prints its path (on stderr when the dump goes to stdout)."""
    try:
        save_figure(fig, path, dpi)
    except ReportError as e:
        fail(str(e))
    print(path, file=sys.stderr if dump == "-" else sys.stdout)


# ---------------------------------------------------------------------------------------------
# A sweep output folder


class Dim:
    """A dimension of a sweep's points: a grid axis (values from the plan), a random axis (no
    values to map) or the bases."""

    def __init__(self, name, kind, values=()):
        self.name, self.kind = name, kind
        self.values = list({key_of(v): v for v in values}.values())
        self.index = {key_of(v): i for i, v in enumerate(self.values)}


class Sweep:
    """sweep.json (the plan) and the metrics of the finished points of a sweep output folder."""

    def __init__(self, folder):
        self.folder = folder
        if not os.path.isdir(folder):
            fail(f"{folder}: {'not a folder' if os.path.exists(folder) else 'no such folder'} "
                 "(give the output folder of `cranebench sweep`)")
        self.plan_path = os.path.join(folder, "sweep.json")
        if not os.path.isfile(self.plan_path):
            hint = (" (it holds a metrics file: a `cranebench run` output? Maps need a sweep; the "
                    "pareto figure takes run folders)"
                    if any(os.path.isfile(os.path.join(folder, f))
                           for f in ("metrics.json", "metrics.csv")) else "")
            fail(f"{folder}: no sweep.json: not an output folder of `cranebench sweep`{hint}")
        try:
            with open(self.plan_path, encoding="utf-8") as f:
                plan = json.load(f)
        except (OSError, ValueError) as e:
            fail(f"{self.plan_path}: cannot be read as JSON ({e})")
        if not isinstance(plan, dict) or "cranebench_sweep_format" not in plan:
            fail(f"{self.plan_path}: no 'cranebench_sweep_format' member: not the plan of "
                 "`cranebench sweep`")
        for key, kind in (("axes", list), ("points", list), ("bases", list)):
            if not isinstance(plan.get(key), kind):
                fail(f"{self.plan_path}: '{key}' is not a list: not the plan of `cranebench sweep`")
        self.plan = plan
        self.points = plan["points"]
        self.dims = {BASE_DIM: Dim(BASE_DIM, "base", [b.get("name") for b in plan["bases"]])}
        for a in plan["axes"]:
            self.dims[a["name"]] = (Dim(a["name"], "grid", a["values"]) if "values" in a
                                    else Dim(a["name"], "random"))
        self.axis_names = [a["name"] for a in plan["axes"]]
        self.controllers_of_base = {b.get("name"): list(b.get("controllers", []))
                                    for b in plan["bases"]}
        self.controllers = sorted(dict.fromkeys(c for cs in self.controllers_of_base.values()
                                                for c in cs), key=controller_order)

        self.table = read_table(folder, "the metrics of the sweep")
        if self.table.kind != "sweep":
            fail(f"{self.table.path}: the metrics of a `cranebench run`, not of a sweep")
        self.runs = {}  # (point index, controller) -> record
        for r in self.table:
            i = r["point"]
            if not 0 <= i < len(self.points) or self.points[i].get("name") != r["point_name"]:
                fail(f"{self.table.path}: run {r['name']} names point {r['point_name']}, which "
                     f"{self.plan_path} does not have: the metrics are of another sweep")
            self.runs[(i, r["controller"])] = r
        finished = {i for i, _ in self.runs}
        self.missing = [p["name"] for p in self.points if p["point"] not in finished]

    def dim(self, name, option):
        if name not in self.dims:
            bases = len(self.dims[BASE_DIM].values)
            fail(f"{option} {name}: {self.plan_path} has no axis '{name}'; axes: "
                 f"{', '.join(self.axis_names) or '(none)'}"
                 + (f", and '{BASE_DIM}' (its {bases} bases)" if bases > 1 else ""))
        d = self.dims[name]
        if d.kind == "random":
            grid = [n for n in self.axis_names if self.dims[n].kind == "grid"]
            fail(f"{option} {name}: axis '{name}' of {self.plan_path} is random (Monte-Carlo "
                 f"draws): it has no grid values to map; grid axes: {', '.join(grid) or '(none)'}")
        return d

    def coordinate(self, point, dim):
        """The index of a point's value on a grid dimension (or its base)."""
        if dim.kind == "base":
            return dim.index[key_of(point["base"])]
        return dim.index[key_of(point["values"][self.axis_names.index(dim.name)])]

    def incomplete_text(self):
        shard = (self.table.sweep or {}).get("shard", "0/1")
        stored = os.path.join(self.folder, "points")
        files = {f[:-len(".json")] for f in (os.listdir(stored) if os.path.isdir(stored) else ())
                 if f.endswith(".json")}
        newer = sorted(files & set(self.missing))
        text = (f"{self.folder}: incomplete sweep: {len(self.missing)} of {len(self.points)} "
                f"points missing ({', '.join(self.missing[:8])}"
                f"{', ...' if len(self.missing) > 8 else ''})")
        if shard != "0/1":
            text += f"; this is shard {shard}: `cranebench merge` the shards first"
        if newer:
            text += (f"; points/ holds {len(newer)} finished point(s) that {self.table.path.name} "
                     f"lacks ({', '.join(newer[:4])}{', ...' if len(newer) > 4 else ''}): "
                     f"`cranebench merge {self.folder} --out {self.folder} --allow-incomplete` "
                     "rebuilds it")
        return text


# ---------------------------------------------------------------------------------------------
# map


def map_cells(sweep, metric, x, y, facet, controllers, how):
    """The panels of the map: {(facet index, controller): {(iy, ix): cell}} with, per cell,
    state (ok, failed, never, missing, absent), value (ok only), runs (finished), failed, never,
    missing (planned but not finished)."""
    facet_values = facet.values if facet else [None]
    panels = {}
    for fi in range(len(facet_values)):
        for c in controllers:
            panels[(fi, c)] = {(iy, ix): {"planned": 0, "values": [], "failed": 0}
                               for iy in range(len(y.values)) for ix in range(len(x.values))}
    for p in sweep.points:
        fi = sweep.coordinate(p, facet) if facet else 0
        at = (sweep.coordinate(p, y), sweep.coordinate(p, x))
        for c in controllers:
            if c not in sweep.controllers_of_base.get(p["base"], []):
                continue
            cell = panels[(fi, c)][at]
            cell["planned"] += 1
            r = sweep.runs.get((p["point"], c))
            if r is None:
                continue
            if r["status"] != "ok":
                cell["failed"] += 1
            else:
                cell["values"].append(metric_value(r, metric))
    for cells in panels.values():
        for at, cell in cells.items():
            values = cell.pop("values")
            runs = len(values) + cell["failed"]
            cell.update(runs=runs, never=values.count(NEVER), missing=cell.pop("planned") - runs,
                        value=None)
            if runs + cell["missing"] == 0:
                cell["state"] = "absent"
            elif runs == 0:
                cell["state"] = "missing"
            elif not values:
                cell["state"] = "failed"
            else:
                v = aggregate(values, how)
                cell["state"] = "never" if v == NEVER else "ok"
                cell["value"] = json_number(v)
    return facet_values, panels


def aggregation_text(sweep, x, y, facet, how, cells_runs):
    """What a cell is, in words, for the figure and the dump."""
    others = [n for n in sweep.axis_names if n not in (x.name, y.name, facet and facet.name)]
    parts = [f"{n} ({len(sweep.dims[n].values)} values)" if sweep.dims[n].kind == "grid"
             else f"{n} (random draws)" for n in others]
    if (len(sweep.dims[BASE_DIM].values) > 1 and BASE_DIM not in sweep.axis_names
            and BASE_DIM not in (x.name, y.name, facet and facet.name)):
        parts.append(f"the {len(sweep.dims[BASE_DIM].values)} bases")
    if cells_runs <= 1:
        return "each cell: one run", []
    over = " × ".join(parts) if parts else "the repetitions of each grid point"
    return (f"each cell: the {how} over {over} (up to {cells_runs} runs a cell); failed runs left "
            "out, never counted as longer than any value", others)


def run_map(args):
    sweep = Sweep(args.sweep)
    check_metric(args.metric, sweep.table, "--metric")
    grid = [n for n in sweep.axis_names if sweep.dims[n].kind == "grid"]
    if len(sweep.dims[BASE_DIM].values) > 1 and BASE_DIM not in sweep.axis_names:
        grid.append(BASE_DIM)
    x_name = args.x or next((n for n in grid if n not in (args.y, args.facet)), None)
    y_name = args.y or next((n for n in grid if n not in (x_name, args.facet)), None)
    if x_name is None or y_name is None:
        random = [n for n in sweep.axis_names if sweep.dims[n].kind == "random"]
        fail(f"{sweep.plan_path}: a map needs two grid dimensions (--x, --y); the sweep has "
             f"{len(grid)}{': ' if grid else ''}{', '.join(grid)}"
             + (f" (random axes, which have no grid values: {', '.join(random)})"
                if random else ""))
    x, y = sweep.dim(x_name, "--x"), sweep.dim(y_name, "--y")
    facet = sweep.dim(args.facet, "--facet") if args.facet else None
    names = [d.name for d in (x, y, facet) if d]
    if len(set(names)) != len(names):
        fail(f"--x, --y and --facet must be different dimensions, got {', '.join(names)}")
    controllers = parse_controllers(args.controllers, sweep.controllers, sweep.plan_path)
    if sweep.missing and not args.allow_incomplete:
        fail(sweep.incomplete_text() + "; --allow-incomplete plots the finished points (missing "
             "cells marked)")
    if sweep.missing:
        sys.stderr.write(f"{PROG}: warning: {sweep.incomplete_text()}; plotting the finished "
                         "points\n")

    facet_values, panels = map_cells(sweep, args.metric, x, y, facet, controllers, args.aggregate)
    most = max((c["runs"] + c["missing"] for cells in panels.values() for c in cells.values()),
               default=0)
    agg_text, aggregated = aggregation_text(sweep, x, y, facet, args.aggregate, most)
    finite = [c["value"] for cells in panels.values() for c in cells.values()
              if c["state"] == "ok"]
    vmin = args.vmin if args.vmin is not None else (min(finite) if finite else None)
    vmax = args.vmax if args.vmax is not None else (max(finite) if finite else None)
    log = args.colour_scale == "log"
    if log and vmin is not None and vmin <= 0:
        fail(f"--colour-scale log: the scale would start at {vmin:g} "
             f"({'--vmin' if args.vmin is not None else 'the lowest cell'}); a log scale needs "
             "values > 0 (give --vmin)")
    if vmin is None or vmax is None:  # no cell has a value: any range
        vmin, vmax = (1.0, 10.0) if log else (0.0, 1.0)
    if vmax <= vmin:
        vmin, vmax = ((vmin / 2, vmin * 2) if log else (vmin - 0.5, vmin + 0.5)) \
            if vmin == vmax else (vmax, vmin)
    source = display_path(sweep.folder)

    if args.dump:
        write_dump(args.dump, {
            "figure": "map", "source": source, "metric": args.metric,
            "x": {"name": x.name, "values": x.values}, "y": {"name": y.name, "values": y.values},
            "facet": {"name": facet.name, "values": facet.values} if facet else None,
            "aggregate": args.aggregate, "aggregated_over": aggregated, "cell": agg_text,
            "colour_scale": {"vmin": vmin, "vmax": vmax, "kind": args.colour_scale},
            "points_expected": len(sweep.points), "points_missing": len(sweep.missing),
            "panels": [{"controller": c, "facet_value": facet_values[fi],
                        "cells": [{"x": x.values[ix], "y": y.values[iy], **cell}
                                  for (iy, ix), cell in sorted(cells.items())]}
                       for (fi, c), cells in panels.items()]})
    draw_map(args, sweep, x, y, facet, facet_values, controllers, panels, (vmin, vmax), agg_text,
             source)
    return 0


def cell_notes(cell):
    """The counts a cell shows under its value: "1/3 failed", "2/3 never", "1 missing" (of its
    finished runs; missing: planned, not finished), leaving out the one its mark already says
    for all of them (a failed cell whose runs all failed)."""
    notes = []
    for k in ("failed", "never", "missing"):
        n = cell[k]
        if n and not (cell["state"] == k and (k == "missing" or n == cell["runs"])):
            notes.append(f"{n} missing" if k == "missing" else f"{n}/{cell['runs']} {k}")
    return notes


def draw_map(args, sweep, x, y, facet, facet_values, controllers, panels, scale, agg_text,
             source):
    plt = pyplot()
    from matplotlib.colors import LogNorm, Normalize
    from matplotlib.patches import Patch, Rectangle

    states = {c["state"] for cells in panels.values() for c in cells.values()}
    partial = any(cell_notes(c) for cells in panels.values() for c in cells.values())
    handles = [Patch(facecolor=MARKS[s]["face"], hatch=MARKS[s]["hatch"], edgecolor="0.4",
                     label=MARKS[s]["legend"] + ("" if s in states else " (none here)"))
               for s in MARKS if s in states or s in ("failed", "never")]
    if partial:
        handles.append(Patch(fill=False, edgecolor=PARTIAL_COLOUR, linewidth=1.4,
                             label="red outline: some runs of the cell failed, never settled or "
                                   "are missing (counts in the cell)"))

    nx, ny = len(x.values), len(y.values)
    rows, cols = len(facet_values), len(controllers)
    # The layout in inches: tick labels (7 pt, about 0.055 in a character) set the margins.
    x_labels, y_labels = [value_text(v) for v in x.values], [value_text(v) for v in y.values]
    rotate = max(len(t) for t in x_labels) > 5
    x_tick_in = 0.04 * max(len(t) for t in x_labels) + 0.1 if rotate else 0.15
    y_tick_in = 0.055 * max(len(t) for t in y_labels) + 0.1
    title_in = 0.42 if facet else 0.25
    axes_w, axes_h = min(max(0.6 * nx, 2.0), 5.0), min(max(0.45 * ny, 1.6), 4.0)
    left_in, right_in, gap_w = 0.35 + y_tick_in, 1.5, 0.35 + y_tick_in
    width = max(left_in + cols * axes_w + (cols - 1) * gap_w + right_in, 7.5)
    axes_w = (width - left_in - right_in - (cols - 1) * gap_w) / cols
    legend_cols = 2 if width >= 11 else 1
    gap_h = title_in + x_tick_in + 0.35
    head_in = 0.95 + title_in
    foot_in = 0.45 + 0.17 * math.ceil(len(handles) / legend_cols) + x_tick_in + 0.35
    height = head_in + rows * axes_h + (rows - 1) * gap_h + foot_in
    fig, axes = plt.subplots(rows, cols, squeeze=False, figsize=(width, height))
    norm = (LogNorm if args.colour_scale == "log" else Normalize)(*scale)
    cmap = plt.get_cmap("viridis")
    annotate = not args.no_values and nx <= 14 and ny <= 14
    colours = controller_colours(controllers)
    for (fi, c), cells in panels.items():
        ax = axes[fi][controllers.index(c)]
        image = [[math.nan] * nx for _ in range(ny)]
        for (iy, ix), cell in cells.items():
            if cell["state"] == "ok":
                image[iy][ix] = cell["value"]
        mesh = ax.imshow(image, origin="lower", cmap=cmap, norm=norm, aspect="auto",
                         interpolation="nearest", extent=(-0.5, nx - 0.5, -0.5, ny - 0.5))
        for (iy, ix), cell in sorted(cells.items()):
            state, notes = cell["state"], cell_notes(cell)
            if state in MARKS:
                m = MARKS[state]
                ax.add_patch(Rectangle((ix - 0.5, iy - 0.5), 1, 1, facecolor=m["face"],
                                       hatch=m["hatch"], edgecolor="0.6", linewidth=0))
                text, colour = m["text"], m["text_colour"]
                size = 7
            else:
                r, g, b, _ = cmap(norm(cell["value"]))
                colour = "black" if 0.299 * r + 0.587 * g + 0.114 * b > 0.5 else "white"
                text, size = number_text(cell["value"]), 7
            if notes:
                ax.add_patch(Rectangle((ix - 0.45, iy - 0.45), 0.9, 0.9, fill=False,
                                       edgecolor=PARTIAL_COLOUR, linewidth=1.4))
            if not annotate:
                continue
            if text:
                ax.text(ix, iy + (0.13 if notes else 0), text, ha="center", va="center",
                        fontsize=size, color=colour,
                        bbox=(dict(boxstyle="square,pad=0.1", fc="white", ec="none")
                              if m_hatched(state) else None))
            if notes:
                ax.text(ix, iy - (0.2 if text else 0), "\n".join(notes), ha="center",
                        va="center", fontsize=5.5, color=colour,
                        bbox=(dict(boxstyle="square,pad=0.1", fc="white", ec="none")
                              if m_hatched(state) else None))
        # White lines between the cells, over the marks, so neighbouring marks stay apart.
        ax.set_xticks([i - 0.5 for i in range(1, nx)], minor=True)
        ax.set_yticks([i - 0.5 for i in range(1, ny)], minor=True)
        ax.grid(which="minor", color="white", linewidth=1.5)
        ax.tick_params(which="minor", length=0)
        ax.set_axisbelow(False)
        ax.set_xticks(range(nx))
        ax.set_xticklabels(x_labels, fontsize=7, rotation=45 if rotate else 0,
                           ha="right" if rotate else "center",
                           rotation_mode="anchor" if rotate else "default")
        ax.set_yticks(range(ny))
        ax.set_yticklabels(y_labels, fontsize=7)
        ax.set_xlabel(x.name, fontsize=8)
        if controllers.index(c) == 0:
            ax.set_ylabel(y.name, fontsize=8)
        title = c if facet is None else f"{c}\n{facet.name} = {value_text(facet_values[fi])}"
        ax.set_title(title, fontsize=9, color=colours[c])
    fig.subplots_adjust(left=left_in / width, right=1 - right_in / width,
                        top=1 - head_in / height, bottom=foot_in / height,
                        wspace=gap_w / axes_w, hspace=gap_h / axes_h)
    bar_ax = fig.add_axes((1 - (right_in - 0.3) / width, foot_in / height, 0.16 / width,
                           1 - (head_in + foot_in) / height))
    bar = fig.colorbar(mesh, cax=bar_ax)
    bar.set_label(metric_label(args.metric) + ("\n(one scale for every panel)" if "ok" in states
                                                else "\n(no cell has a value)"), fontsize=8)
    bar.ax.tick_params(labelsize=7)
    fig.legend(handles=handles, loc="lower left", bbox_to_anchor=(0.01, 0.3 / height),
               ncol=legend_cols, fontsize=6.5, frameon=False)
    fig.suptitle(f"Robustness map: {metric_label(args.metric)}, per law", fontsize=11,
                 y=1 - 0.1 / height)
    description = sweep.plan.get("description") or ""
    lines = textwrap.wrap(description, 150, max_lines=2, placeholder=" ...") + [agg_text]
    fig.text(0.5, 1 - 0.42 / height, "\n".join(lines), ha="center", va="top", fontsize=7,
             color="0.2")
    runs = sum(c["runs"] for cells in panels.values() for c in cells.values())
    footer(fig, f"source: {source} (sweep.json, {sweep.table.path.name}; "
                f"{len(sweep.points) - len(sweep.missing)} of {len(sweep.points)} points, "
                f"{runs} runs drawn) · tools/robustness_figures.py map", height)
    write_png(fig, args.out or os.path.join(sweep.folder, "robustness_map.png"), args.dpi,
              args.dump)
    plt.close(fig)


# ---------------------------------------------------------------------------------------------
# pareto


def pareto_front(points):
    """The points (x, y) that no other point beats: lower-or-equal on both and lower on one.
    Sorted by x (then y)."""
    ordered = sorted(points)
    front, best_y = [], math.inf
    for px, py in ordered:
        if py < best_y or (front and (px, py) == front[-1]):
            front.append((px, py))
            best_y = min(best_y, py)
    return front


def run_pareto(args):
    inputs = {}  # label -> {"paths": [...], "records": [...]}: folders of one label are pooled
    for spec in args.input:
        label, sep, path = spec.partition("=")
        if not sep or not label or not path:
            fail(f"--input {spec}: expected LABEL=DIR (a `cranebench run` or `cranebench sweep` "
                 "output folder, or a metrics file)")
        group = inputs.setdefault(label, {"paths": [], "records": []})
        if os.path.realpath(path) in map(os.path.realpath, group["paths"]):
            fail(f"--input {spec}: {path} is given twice for the label '{label}'")
        table = read_table(path, f"--input {label}")
        check_metric(args.metric, table, "--metric")
        check_metric(args.chattering, table, "--chattering")
        group["paths"].append(path)
        group["records"] += list(table)
    known = sorted(dict.fromkeys(r["controller"] for g in inputs.values() for r in g["records"]),
                   key=controller_order)
    controllers = parse_controllers(args.controllers, known, "the inputs")

    points, counts = [], []
    for label, group in inputs.items():
        failed = {}
        for c in controllers:
            runs = [r for r in group["records"] if r["controller"] == c]
            ok = [r for r in runs if r["status"] == "ok"]
            failed[c] = len(runs) - len(ok)
            xy = [(metric_value(r, args.chattering), metric_value(r, args.metric), r["name"])
                  for r in ok]
            if args.per == "input" and xy:
                xs = [p[0] for p in xy if p[0] != NEVER]
                xy = [(aggregate(xs, "median") if xs else NEVER,
                       aggregate([p[1] for p in xy], "median"), f"median of {len(xy)} runs")]
            points += [{"label": label, "controller": c, "run": name, "x": px, "y": py}
                       for px, py, name in xy]
        counts.append({"label": label, "source": ", ".join(map(display_path, group["paths"])),
                       "runs": sum(1 for r in group["records"] if r["controller"] in controllers),
                       "failed": failed})
    if not any(p["x"] != NEVER for p in points):
        fail(f"no run with status ok has a {args.chattering} to draw (inputs: "
             + ", ".join(f"{label}={', '.join(g['paths'])}" for label, g in inputs.items()) + ")")
    fronts = {}
    for c in controllers:
        drawn = [(p["x"], p["y"]) for p in points if p["controller"] == c and p["x"] != NEVER
                 and p["y"] != NEVER]
        fronts[c] = pareto_front(drawn)
        on = set(fronts[c])
        for p in points:
            if p["controller"] == c:
                p["on_front"] = (p["x"], p["y"]) in on
    if args.dump:
        write_dump(args.dump, {
            "figure": "pareto", "x_metric": args.chattering, "y_metric": args.metric,
            "per": args.per, "inputs": counts,
            "points": [{**p, "x": json_number(p["x"]), "y": json_number(p["y"])} for p in points],
            "fronts": {c: [list(p) for p in f] for c, f in fronts.items()}})
    draw_pareto(args, list(inputs), controllers, points, fronts, counts)
    return 0


def draw_pareto(args, labels, controllers, points, fronts, counts):
    plt = pyplot()
    from matplotlib.lines import Line2D

    colours = controller_colours(controllers)
    markers = {label: LABEL_MARKERS[i % len(LABEL_MARKERS)] for i, label in enumerate(labels)}
    xs = [p["x"] for p in points if p["x"] != NEVER]
    ys = [p["y"] for p in points if p["y"] != NEVER and p["x"] != NEVER]
    log_x = args.x_scale == "log" or (args.x_scale == "auto" and min(xs) > 0
                                      and max(xs) / min(xs) > 30)
    y_top = max(ys) if ys else 1.0
    never_y = y_top * 1.12 if y_top > 0 else 1.0
    width, height = 10.0, 6.0
    fig, ax = plt.subplots(figsize=(width, height))
    if log_x:
        ax.set_xscale("log")
    for c in controllers:
        front = fronts[c]
        if len(front) > 1:
            ax.step([p[0] for p in front], [p[1] for p in front], where="post",
                    color=colours[c], linewidth=1.2, alpha=0.8, zorder=2)
        for p in points:
            if p["controller"] != c or p["x"] == NEVER:
                continue
            never = p["y"] == NEVER
            ax.scatter([p["x"]], [never_y if never else p["y"]], marker=markers[p["label"]],
                       s=46 if p["on_front"] else 30,
                       facecolors="none" if never else colours[c], edgecolors=colours[c]
                       if not p["on_front"] else "black", linewidths=0.9, alpha=0.9, zorder=3)
    if any(p["y"] == NEVER for p in points):
        ax.axhline(never_y, color="0.5", linestyle=":", linewidth=0.8, zorder=1)
        ax.text(0.005, never_y, " never", transform=ax.get_yaxis_transform(), ha="left",
                va="bottom", fontsize=7, color="0.35")
    ax.set_ylim(bottom=0, top=never_y * 1.06)
    ax.set_xlabel(metric_label(args.chattering) + (" (log scale)" if log_x else ""), fontsize=9)
    ax.set_ylabel(metric_label(args.metric), fontsize=9)
    ax.grid(True, linewidth=0.3, alpha=0.6)
    ax.tick_params(labelsize=8)
    handles = [Line2D([], [], color=colours[c], marker="s", linestyle="-", markersize=6,
                      label=f"{c} (line: its Pareto front)") for c in controllers]
    handles += [Line2D([], [], color="0.3", marker=markers[label], linestyle="none",
                       markerfacecolor="0.6", label=label) for label in labels]
    handles.append(Line2D([], [], color="black", marker="o", linestyle="none",
                          markerfacecolor="white", label="black edge: on the front"))
    ax.legend(handles=handles, fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0),
              frameon=False)
    per = ("one marker per run" if args.per == "run" else
           "one marker per input and law: the medians over its runs (never counts as longer than "
           "any time)")
    fig.suptitle(f"Pareto: {metric_label(args.metric)} against chattering; lower-left is better",
                 fontsize=11, x=0.08, ha="left", y=1 - 0.1 / height)
    fig.text(0.08, 1 - 0.45 / height, f"{per}. Hollow, on the top band: never settled (on no "
             "front).", fontsize=7.5, color="0.2", ha="left", va="top")
    failed = [f"{n['label']}/{c}: {k}" for n in counts for c, k in n["failed"].items() if k]
    lines = ["sources: " + ", ".join(f"{n['label']}={n['source']} ({n['runs']} runs)"
                                     for n in counts)]
    lines.append("failed runs, not drawn: " + (", ".join(failed) if failed else "none"))
    lines.append("tools/robustness_figures.py pareto")
    footer(fig, "\n".join(textwrap.shorten(t, 170) for t in lines), height)
    fig.subplots_adjust(left=0.08, right=0.7, top=0.86, bottom=0.2)
    write_png(fig, args.out, args.dpi, args.dump)
    plt.close(fig)


# ---------------------------------------------------------------------------------------------


def main():
    parser = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    m = sub.add_parser("map", help="heat maps of a metric over two dimensions of a sweep, per law")
    m.add_argument("sweep", help="output folder of `cranebench sweep` (sweep.json, metrics.json)")
    m.add_argument("--metric", default=DEFAULT_METRIC,
                   help=f"metric of each cell (default {DEFAULT_METRIC})")
    m.add_argument("--x", help="dimension across (a grid axis, or 'base'; default the first)")
    m.add_argument("--y", help="dimension up (default the next grid axis)")
    m.add_argument("--facet", help="one row of panels per value of this dimension")
    m.add_argument("--aggregate", choices=AGGREGATES, default="median",
                   help="statistic over the runs of a cell (default median)")
    m.add_argument("--controllers", help="comma-separated laws, in panel order (default all)")
    m.add_argument("--vmin", type=float, help="colour scale low end (default the lowest cell)")
    m.add_argument("--vmax", type=float, help="colour scale high end (default the highest cell)")
    m.add_argument("--colour-scale", choices=("linear", "log"), default="linear",
                   help="log: for metrics that span decades (chattering); needs values > 0")
    m.add_argument("--allow-incomplete", action="store_true",
                   help="plot an incomplete sweep (missing cells marked)")
    m.add_argument("--no-values", action="store_true", help="no numbers in the cells")
    m.add_argument("--out", help="PNG to write (default SWEEP/robustness_map.png)")
    m.add_argument("--dump", help="also write the cells as JSON to this file ('-': stdout)")
    m.add_argument("--dpi", type=int, default=110)
    p = sub.add_parser("pareto", help="swing-reduction time against chattering, per law and label")
    p.add_argument("--input", action="append", required=True, metavar="LABEL=DIR",
                   help="a labelled `cranebench run`/`sweep` output folder or metrics file "
                        "(repeat)")
    p.add_argument("--out", required=True, help="PNG to write")
    p.add_argument("--metric", default=DEFAULT_METRIC, help=f"y (default {DEFAULT_METRIC})")
    p.add_argument("--chattering", default=DEFAULT_CHATTERING,
                   help=f"x (default {DEFAULT_CHATTERING}, the sum of both axes)")
    p.add_argument("--per", choices=("run", "input"), default="run",
                   help="a marker per run (default) or per input and law (medians)")
    p.add_argument("--controllers", help="comma-separated laws (default all)")
    p.add_argument("--x-scale", choices=("auto", "linear", "log"), default="auto",
                   help="auto: log when the chattering spans more than a factor 30")
    p.add_argument("--dump", help="also write the points and fronts as JSON ('-': stdout)")
    p.add_argument("--dpi", type=int, default=110)
    args = parser.parse_args()
    return run_map(args) if args.command == "map" else run_pareto(args)


if __name__ == "__main__":
    sys.exit(main())
