#!/usr/bin/python3
"""results/FAIR_COMPARISON.md and its figures from the outputs of scripts/fair_comparison.sh.

    /usr/bin/python3 tools/fair_comparison_report.py OUT --cranebench BIN --out FILE.md
        [--figures-dir DIR] [--wall-time-s S] [--held-out-wall-time-s S] [--resamples N]
        [--seed N]

OUT (default layout of scripts/fair_comparison.sh) holds, for study s in {a, b} and each law:
tune-<s>-<law>/tune.json (`cranebench tune`), scenarios-untuned/ and scenarios-<s>-<law>/
(`cranebench run harsh rig-harsh`), mc-untuned/ and mc-<s>-<law>/ (the held-out Monte-Carlo
sweep), map-untuned/, map-a/, map-b/ (the payload mass x rope length grid). Every number of the
report is computed here from those files (metrics read through python/cranebench_results); the
gain sets are resolved by the binary (`cranebench validate --print-resolved`); the fixed text is
tools/templates/fair_comparison.md.in. The figures are drawn by tools/robustness_figures.py.

Statistics. A run's t_red(0.02 rad) of a window counts as the window's length when the swing never
stays below 0.02 rad or the run failed (as in the tune objective), so every draw has a value and
the medians of the laws stay paired. Medians come with percentile-bootstrap 95 % confidence
intervals: `--resamples` resamples (default 2000) of the draws with replacement from
numpy.random.default_rng(--seed) (default 13), the same generator state for every statistic, so
the report is the same on every run and a paired difference resamples whole draws.

Exit status: 0 written, 2 bad input (a missing or malformed output, draws that are not paired).
"""
import argparse
import json
import os
import subprocess
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir, "python"))
try:
    from cranebench_results import ResultsError, read_metrics  # noqa: E402
except ImportError as e:  # an environment problem, not an input problem
    sys.stderr.write(f"fair_comparison_report.py: {e}; run it with Debian's /usr/bin/python3 "
                     "(python3-numpy, python3-h5py, python3-matplotlib)\n")
    sys.exit(2)

from reportlib import TOOLS_DIR, ReportError, Templates, controller_order, resolve  # noqa: E402

PROG = "fair_comparison_report.py"
LAWS = ("proposed-asmc", "zhu-khayati-asmc", "ngo-hong-smc")
STUDIES = ("a", "b")
GAIN_SETS = ("untuned", "a", "b")  # untuned: the shared retuned gain set
GAIN_SET_TEXT = {"untuned": "untuned (`retuned`)", "a": "tuned (a)", "b": "tuned (b)"}
T_RED = "t_red_0.02rad_s"
WINDOWS = ("w0", "w1")  # from t = 0 and from the impact
PAIRS = (("proposed-asmc", "zhu-khayati-asmc"), ("proposed-asmc", "ngo-hong-smc"),
         ("zhu-khayati-asmc", "ngo-hong-smc"))


# ---------------------------------------------------------------------------------------------
# Statistics


def window_t_red(record, window):
    """(value [s], never, failed) of a run's t_red(0.02 rad) in a window: the window's length when
    the swing never stays below the threshold or the run failed."""
    m = record["metrics"]
    length = m[f"{window}.end_s"] - m[f"{window}.start_s"]
    if record["status"] != "ok":
        return length, False, True
    value = m[f"{window}.{T_RED}"]
    return (length, True, False) if value is None else (value, False, False)


def chattering(record):
    """chattering_ux + chattering_uy [N/s] of an ok run, else None."""
    if record["status"] != "ok":
        return None
    m = record["metrics"]
    return m["chattering_ux_N_per_s"] + m["chattering_uy_N_per_s"]


def max_force(record):
    """max(|u_x|, |u_y|) [N] of an ok run, else None."""
    if record["status"] != "ok":
        return None
    m = record["metrics"]
    return max(m["max_abs_ux_N"], m["max_abs_uy_N"])


def bootstrap_median(values, resamples, seed):
    """(median, low, high): the sample median and its percentile-bootstrap 95 % interval, from
    `resamples` resamples with replacement drawn by numpy.random.default_rng(seed). The same
    seed and number of values give the same resamples, so two statistics over the same draws
    (e.g. two laws, or their paired differences) are resampled alike."""
    v = np.asarray(values, dtype=float)
    if v.ndim != 1 or v.size == 0:
        raise ReportError("bootstrap_median: no values")
    rng = np.random.default_rng(seed)
    index = rng.integers(0, v.size, size=(resamples, v.size))
    medians = np.median(v[index], axis=1)
    low, high = np.percentile(medians, [2.5, 97.5])
    return float(np.median(v)), float(low), float(high)


def paired(first, second, what):
    """The values of two {draw: value} maps in draw order; refuses maps of different draws."""
    if first.keys() != second.keys():
        only = sorted(set(first) ^ set(second))[:4]
        raise ReportError(f"{what}: the draws are not paired (e.g. {', '.join(map(str, only))} "
                          "in one only)")
    keys = sorted(first)
    return np.array([first[k] for k in keys]), np.array([second[k] for k in keys])


def ci_text(stat, digits=2):
    median, low, high = stat
    return f"{median:.{digits}f} [{low:.{digits}f}, {high:.{digits}f}]"


def markdown_table(header, rows, align=None):
    """A Markdown table; `align` one of 'l'/'r' per column (default: first left, others right)."""
    align = align or ["l"] + ["r"] * (len(header) - 1)
    lines = ["| " + " | ".join(header) + " |",
             "|" + "|".join(":---" if a == "l" else "---:" for a in align) + "|"]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


# ---------------------------------------------------------------------------------------------
# The Monte-Carlo


class MonteCarlo:
    """The paired held-out Monte-Carlo of one gain set: per law, per draw (point index) the
    t_red of each window, never and failed flags, chattering and max force."""

    def __init__(self, records, what):
        """records: (run record, the file it comes from) pairs, every law of one gain set."""
        self.what = what
        self.draws = {}       # law -> {point: {window: t_red}}
        self.axis_values = {}  # point -> axis values (the draw), the same for every law
        self.counts = {}      # law -> {"never.w0": n, ..., "failed": n}
        self.chattering = {}  # law -> [N/s] of ok runs
        self.force = {}       # law -> [N] of ok runs
        for r, path in records:
            self.add(r, path)
        for law in self.draws:
            if self.draws[law].keys() != self.axis_values.keys():
                raise ReportError(f"{what}: {law} has {len(self.draws[law])} of the "
                                  f"{len(self.axis_values)} draws: not paired")

    @classmethod
    def read(cls, folders, what):
        """The Monte-Carlo of the sweep output folders `folders` (one per law, or one for all)."""
        records = []
        for folder in folders:
            try:
                table = read_metrics(folder)
            except ResultsError as e:
                raise ReportError(str(e)) from None
            if table.kind != "sweep":
                raise ReportError(f"{table.path}: not the metrics of a sweep")
            records += [(r, table.path) for r in table]
        return cls(records, what)

    def add(self, r, path):
        law, point = r["controller"], r["point"]
        values = json.dumps(r["axis_values"], sort_keys=True)
        if self.axis_values.setdefault(point, values) != values:
            raise ReportError(f"{path}: point {r['point_name']} has other axis values than the "
                              f"same point of the other laws of {self.what}: not paired")
        if point in self.draws.setdefault(law, {}):
            raise ReportError(f"{path}: {law} runs point {r['point_name']} twice")
        counts = self.counts.setdefault(law, {"failed": 0, **{f"never.{w}": 0 for w in WINDOWS}})
        self.draws[law][point] = {}
        for w in WINDOWS:
            value, never, failed = window_t_red(r, w)
            self.draws[law][point][w] = value
            counts[f"never.{w}"] += never
        counts["failed"] += r["status"] != "ok"
        if r["status"] == "ok":
            self.chattering.setdefault(law, []).append(chattering(r))
            self.force.setdefault(law, []).append(max_force(r))

    def values(self, law, window):
        return {p: d[window] for p, d in self.draws[law].items()}


def mc_rows(mcs, resamples, seed):
    """Rows of the Monte-Carlo table, one per (gain set, law), and the statistics behind them:
    {(gain set, law): {"w0": (median, low, high), "w1": ..., "chattering": ..., "force_max": F}}."""
    rows, stats = [], {}
    for g, mc in mcs.items():
        for law in sorted(mc.draws, key=controller_order):
            s = {w: bootstrap_median(list(mc.values(law, w).values()), resamples, seed)
                 for w in WINDOWS}
            c = mc.counts[law]
            ok = mc.chattering.get(law, [])
            s["chattering"] = bootstrap_median(ok, resamples, seed) if ok else None
            s["force_max"] = max(mc.force.get(law, [float("nan")]))
            stats[(g, law)] = s
            rows.append([GAIN_SET_TEXT[g], f"`{law}`", len(mc.draws[law]), ci_text(s["w0"]),
                         c["never.w0"], ci_text(s["w1"]), c["never.w1"], c["failed"],
                         ci_text(s["chattering"], 0) if s["chattering"] else "–",
                         f"{s['force_max']:.1f}"])
    return rows, stats


def difference_rows(mcs, resamples, seed):
    """Rows of the paired differences: within each gain set the three pairs of laws, then each
    law tuned against itself untuned. A difference is first − second per draw (negative: the
    first is faster); `faster` the share of draws where the first is strictly faster."""
    rows, stats = [], {}

    def row(label, first, second, key):
        for w in WINDOWS:
            a, b = paired(first.values(key[1], w), second.values(key[2], w), label)
            d = a - b
            stats[(*key, w)] = bootstrap_median(d, resamples, seed)
            stats[(*key, w, "faster")] = float(np.mean(d < 0))
        rows.append([label, ci_text(stats[(*key, "w0")]),
                     f"{100 * stats[(*key, 'w0', 'faster')]:.0f} %",
                     ci_text(stats[(*key, "w1")]),
                     f"{100 * stats[(*key, 'w1', 'faster')]:.0f} %"])

    for g, mc in mcs.items():
        for first, second in PAIRS:
            if first in mc.draws and second in mc.draws:
                row(f"{GAIN_SET_TEXT[g]}: `{first}` − `{second}`", mc, mc, (g, first, second))
    for g in ("a", "b"):
        if g in mcs and "untuned" in mcs:
            for law in LAWS:
                if law in mcs[g].draws and law in mcs["untuned"].draws:
                    row(f"`{law}`: {GAIN_SET_TEXT[g]} − untuned", mcs[g], mcs["untuned"],
                        (f"{g}-untuned", law, law))
    return rows, stats


# ---------------------------------------------------------------------------------------------
# Reading OUT


def read_json(path):
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except OSError as e:
        raise ReportError(f"{path}: cannot be read ({e.strerror})") from None
    except ValueError as e:
        raise ReportError(f"{path}: not JSON ({e})") from None


def read_runs(folder):
    """{(scenario, controller): record} of a `cranebench run` folder."""
    try:
        table = read_metrics(folder)
    except ResultsError as e:
        raise ReportError(str(e)) from None
    return {(r["scenario"], r["controller"]): r for r in table}


def number(v, digits=3):
    """v to `digits` significant digits, in plain notation; "–" for None."""
    if v is None:
        return "–"
    return f"{v:.0f}" if abs(v) >= 10 ** (digits - 1) else f"{v:.{digits}g}"


def minutes(seconds):
    return "not measured" if seconds is None else f"{seconds / 60:.1f} min"


def gains_text(gains):
    """The searched gains of a tune's best point, e.g. `alpha` 2.1, `kappa` (3.2, 0.41)."""
    parts = []
    for key in sorted(gains):
        v = gains[key]
        parts.append(f"`{key}` " + (f"({number(v[0])}, {number(v[1])})" if isinstance(v, list)
                                    else number(v)))
    return ", ".join(parts)


def ranking(times):
    """Laws fastest first, as text: `a` < `b` < `c`."""
    return " < ".join(f"`{law}`" for law in sorted(times, key=lambda k: (times[k], k)))


def run_figure(args):
    command = [sys.executable, os.path.join(TOOLS_DIR, "robustness_figures.py"), *args]
    done = subprocess.run(command, capture_output=True, text=True)
    if done.returncode != 0:
        raise ReportError(f"{' '.join(command)}: exit {done.returncode}: {done.stderr.strip()}")


def figures(out, figures_dir):
    """The Pareto figure of the held-out Monte-Carlo and the robustness maps (one colour scale
    over the three maps). Returns the file names written, by role."""
    names = {"pareto": "fair_pareto_monte_carlo.png"}
    inputs = ["--input", f"untuned={out}/mc-untuned"]
    for s in STUDIES:
        for law in LAWS:
            inputs += ["--input", f"tuned ({s})={out}/mc-{s}-{law}"]
    run_figure(["pareto", *inputs, "--per", "input",
                "--out", os.path.join(figures_dir, names["pareto"])])
    dumps, scale = {}, []
    for g in GAIN_SETS:
        dump = os.path.join(out, f"map-{g}.dump.json")
        run_figure(["map", f"{out}/map-{g}", "--x", "payload_mass_kg", "--y", "rope_length_m",
                    "--out", os.path.join(out, f"map-{g}.png"), "--dump", dump])
        dumps[g] = read_json(dump)
        scale += [dumps[g]["colour_scale"]["vmin"], dumps[g]["colour_scale"]["vmax"]]
    for g in GAIN_SETS:
        names[f"map-{g}"] = f"fair_map_{g}.png"
        run_figure(["map", f"{out}/map-{g}", "--x", "payload_mass_kg", "--y", "rope_length_m",
                    "--vmin", repr(min(scale)), "--vmax", repr(max(scale)),
                    "--out", os.path.join(figures_dir, names[f"map-{g}"])])
    return names, dumps, (min(scale), max(scale))


# ---------------------------------------------------------------------------------------------
# The report


def make_report(args):
    out = args.out_dir
    templates = Templates("fair_comparison.md.in")
    tunes = {(s, law): read_json(os.path.join(out, f"tune-{s}-{law}", "tune.json"))
             for s in STUDIES for law in LAWS}
    # Each gain set as the binary resolves it (on harsh: `validate harsh --set /gains=FILE`).
    resolved = {g: resolve(args.cranebench, ["harsh"], [f"/gains={g}"])[0]["gains"]
                for g in [os.path.abspath(os.path.join("results", "fair", f"{s}-{law}.json"))
                          for s in STUDIES for law in LAWS] + ["retuned"]}
    limits = sorted({g["force_limit_N"] for g in resolved.values()})
    chattering_limits = sorted({t["objective"]["chattering_limit_N_per_s"]
                                for t in tunes.values()})
    training = sorted({", ".join(f"`{n}`" for n in t["training"]) for t in tunes.values()})
    if len(limits) != 1 or len(chattering_limits) != 1 or len(training) != 1:
        raise ReportError("the tunes and gain sets do not share one force limit, chattering limit "
                          f"and training set: {limits}, {chattering_limits}, {training}")

    tune_rows, training_j, tune_wall = [], {}, []
    for (s, law), t in tunes.items():
        if not t["complete"]:
            raise ReportError(f"{out}/tune-{s}-{law}/tune.json: the tune did not finish "
                              f"(stopped by {t['stopped_by']})")
        # timing.json (scripts/fair_comparison.sh): the invocations that simulated, not a replay
        timing_path = os.path.join(out, f"tune-{s}-{law}", "timing.json")
        timing = read_json(timing_path) if os.path.exists(timing_path) else None
        wall = f"{timing['wall_time_s']:.0f}" if timing else "–"
        tune_wall.append(timing["wall_time_s"] if timing else None)
        training_j[(s, law)] = t["best"]["objective_s"]
        tune_rows.append([s, f"`{law}`", len(t["parameters"]),
                          f"{t['evaluations']} / {t['budget_evaluations']}", t["stopped_by"],
                          wall, f"{t['start']['objective_s']:.4f}",
                          f"{t['best']['objective_s']:.4f}", gains_text(t["best"]["gains"])])

    runs = {"untuned": read_runs(os.path.join(out, "scenarios-untuned"))}
    for s in STUDIES:
        runs[s] = {}
        for law in LAWS:
            runs[s].update(read_runs(os.path.join(out, f"scenarios-{s}-{law}")))
    scenario_rows, scenario_t = [], {}
    for scenario in ("harsh", "rig-harsh"):
        for g in GAIN_SETS:
            for law in LAWS:
                r = runs[g].get((scenario, law))
                if r is None:
                    raise ReportError(f"{out}: no run of {law} on {scenario} with the "
                                      f"{GAIN_SET_TEXT[g]} gains")
                (t0, n0, f0), (t1, n1, _) = (window_t_red(r, w) for w in WINDOWS)
                scenario_t[(scenario, g, law)] = t0
                scenario_rows.append([f"`{scenario}`", GAIN_SET_TEXT[g], f"`{law}`",
                                      "failed" if f0 else ("never" if n0 else f"{t0:.2f}"),
                                      "failed" if f0 else ("never" if n1 else f"{t1:.2f}"),
                                      number(chattering(r), 4), number(max_force(r), 3)])

    mcs = {"untuned": MonteCarlo.read([os.path.join(out, "mc-untuned")], "the untuned Monte-Carlo")}
    for s in STUDIES:
        mcs[s] = MonteCarlo.read([os.path.join(out, f"mc-{s}-{law}") for law in LAWS],
                            f"the study ({s}) Monte-Carlo")
    if len({json.dumps(mc.axis_values, sort_keys=True) for mc in mcs.values()}) != 1:
        raise ReportError(f"{out}: the Monte-Carlo sweeps of the gain sets have different draws")
    mc_table, mc_stats = mc_rows(mcs, args.resamples, args.seed)
    diff_table, diff_stats = difference_rows(mcs, args.resamples, args.seed)

    names, dumps, scale = figures(out, args.figures_dir)
    map_cells = {g: {p["controller"]: [c["value"] for c in p["cells"] if c["state"] == "ok"]
                     for p in dumps[g]["panels"]} for g in GAIN_SETS}

    rank_rows, conclusions = [], []
    for s in STUDIES:
        train = {law: training_j[(s, law)] for law in LAWS}
        mc_med = {law: mc_stats[(s, law)]["w0"][0] for law in LAWS}
        harsh = {law: scenario_t[("harsh", s, law)] for law in LAWS}
        rig = {law: scenario_t[("rig-harsh", s, law)] for law in LAWS}
        rank_rows.append([f"({s})", ranking(train), ranking(harsh), ranking(rig), ranking(mc_med)])
        order = sorted(LAWS, key=lambda k: (mc_med[k], k))
        best, second = order[0], order[1]
        a, b = paired(mcs[s].values(best, "w0"), mcs[s].values(second, "w0"), f"({s})")
        d = bootstrap_median(a - b, args.resamples, args.seed)  # < 0: best is faster
        holds = ranking(train) == ranking(mc_med)
        conclusions.append(templates.fill(
            "conclusion", study=s, best=f"`{best}`", second=f"`{second}`",
            best_s=f"{mc_med[best]:.2f}", second_s=f"{mc_med[second]:.2f}",
            diff=ci_text(d),
            significance=templates.fill("significant" if d[2] < 0 else "not_significant"),
            faster_pct=f"{100 * np.mean(a < b):.0f}",
            chattering=", ".join(f"`{law}` {mc_stats[(s, law)]['chattering'][0]:.0f}"
                                 for law in order),
            force=", ".join(f"`{law}` {mc_stats[(s, law)]['force_max']:.1f}" for law in order),
            ranking_mc=ranking(mc_med), ranking_train=ranking(train),
            holds=templates.fill("holds" if holds else "does_not_hold"),
            harsh=ranking(harsh), rig=ranking(rig)))

    first = next(iter(mcs["untuned"].axis_values.values()))
    map_text = "; ".join(
        f"{GAIN_SET_TEXT[g]}: " + ", ".join(
            f"`{law}` {min(map_cells[g][law]):.2f}–{max(map_cells[g][law]):.2f} s"
            for law in LAWS if map_cells[g].get(law)) for g in GAIN_SETS)
    text = templates.fill(
        "document",
        tune_time=minutes(None if None in tune_wall else sum(tune_wall)),
        held_out_time=minutes(args.held_out_wall_time_s), wall_time=minutes(args.wall_time_s),
        training=training[0], force_limit=f"{limits[0]:g}",
        chattering_limit=f"{chattering_limits[0]:g}",
        draws=str(len(mcs["untuned"].axis_values)), axes=", ".join(
            f"`{k}`" for k in json.loads(first)),
        resamples=str(args.resamples), seed=str(args.seed),
        tune_table=markdown_table(
            ["study", "law", "parameters", "evaluations / budget", "stopped by", "wall [s]",
             "J start [s]", "J best [s]", "tuned gains"], tune_rows,
            ["l", "l", "r", "r", "l", "r", "r", "r", "l"]),
        scenario_table=markdown_table(
            ["scenario", "gains", "law", "t_red w0 [s]", "t_red w1 (impact) [s]",
             "chattering x+y [N/s]", "max \\|u\\| [N]"], scenario_rows,
            ["l", "l", "l", "r", "r", "r", "r"]),
        mc_table=markdown_table(
            ["gains", "law", "draws", "t_red w0 [s]", "never w0", "t_red w1 (impact) [s]",
             "never w1", "failed", "chattering x+y [N/s]", "max \\|u\\| [N]"], mc_table,
            ["l", "l", "r", "r", "r", "r", "r", "r", "r", "r"]),
        diff_table=markdown_table(
            ["difference", "w0 [s]", "first faster (w0)", "w1 [s]", "first faster (w1)"],
            diff_table),
        rank_table=markdown_table(
            ["study", "training (J)", "`harsh` (w0)", "`rig-harsh` (w0)",
             "Monte-Carlo (median w0)"], rank_rows, ["l"] * 5),
        conclusions="\n\n".join(conclusions),
        pareto=names["pareto"], map_untuned=names["map-untuned"], map_a=names["map-a"],
        map_b=names["map-b"], map_scale=f"{scale[0]:.2f}–{scale[1]:.2f} s", map_text=map_text)
    with open(args.out + ".tmp", "w", encoding="utf-8") as f:
        f.write(text + "\n")
    os.replace(args.out + ".tmp", args.out)


def main():
    p = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n\n")[0])
    p.add_argument("out_dir", metavar="OUT", help="the output folder of scripts/fair_comparison.sh")
    p.add_argument("--cranebench", required=True, help="the binary (resolves the gain sets)")
    p.add_argument("--out", required=True, help="the Markdown file to write")
    p.add_argument("--figures-dir", default="results/figures")
    p.add_argument("--wall-time-s", type=float, help="the invocation's wall time, for the text")
    p.add_argument("--held-out-wall-time-s", type=float,
                   help="the wall time of its held-out runs and sweeps, for the text")
    p.add_argument("--resamples", type=int, default=2000, help="bootstrap resamples (2000)")
    p.add_argument("--seed", type=int, default=13, help="bootstrap seed (13)")
    args = p.parse_args()
    try:
        make_report(args)
    except ReportError as e:
        sys.stderr.write(f"{PROG}: {e}\n")
        return 2
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
