#!/usr/bin/python3
"""Cost against accuracy of the integrator candidates, from the CSV of cranebench_integrator_study.

    /usr/bin/python3 tools/plot_integrator_study.py STUDY.csv [STUDY.csv ...] \
        [--out results/figures/integrator_study.png] [--dpi 110]

One panel per (gains, law): x = CPU seconds per 100 s run (median of the study's repeats, log
scale), y = what the law's accuracy bar measures (README "Accuracy bar"; log scale): for the
passive crane and the SMC the largest |dq| (x, y [m], delta, theta [rad]) over every sample, for
the switching laws the largest relative change of a swing metric, against the reference run; one
marker per method family (adams, adams-reinit, bdf, erk, arkode-erk, rk4), each point labelled
with its candidate. The dashed line is the law's bar. Two
kinds of point cannot sit on a log axis and are drawn on the panel's edges instead:
  - a swing metric null ("never") in one run and finite in the other (a mismatch, y = inf): a
    triangle on the top edge, labelled "mismatch";
  - no change at all (y = 0, e.g. an integrator that reproduces the reference's sampled swing
    metrics exactly): a hollow marker on the bottom edge.
Rows that did not run (unavailable, failed, reference-failed, nondeterministic) are not drawn;
each panel counts them. The CSV's '#' header lines (command, machine, load) go in the footer.

Uses Debian's python3-matplotlib and python3-numpy, hence /usr/bin/python3. Exit status: 0 figure
written, 2 bad input (unreadable file, missing columns, nothing to plot).
"""
import argparse
import csv
import math
import os
import sys

# The accuracy bar of each law (README "Accuracy bar"), as the study's table applies it: the
# passive crane and the SMC held to their trajectory, the switching laws to their swing metrics.
from integrator_study_table import METRIC_BAR, TRAJECTORY_BAR

FAMILIES = {  # marker, colour
    "adams": ("o", "tab:blue"),
    "adams-reinit": ("s", "tab:cyan"),
    "bdf": ("D", "tab:purple"),
    "erk": ("^", "tab:red"),
    "arkode-erk": ("v", "tab:orange"),
    "rk4": ("P", "tab:green"),
}
REQUIRED = ["law", "gains", "candidate", "family", "status", "cpu_s_per_100s_median",
            "max_rel_swing_change"]
LAW_ORDER = ["ngo-hong-smc", "zhu-khayati-asmc", "proposed-asmc", "passive"]
TRAJECTORY_COLUMNS = ["max_abs_d_x_m", "max_abs_d_y_m", "max_abs_d_delta_rad", "max_abs_d_theta_rad"]


def accuracy(row):
    """What the law's bar measures for this row, or None when the row has no value."""
    if row["law"] in TRAJECTORY_BAR:
        values = [number(row.get(c, "")) for c in TRAJECTORY_COLUMNS]
        return None if None in values else max(values)
    return number(row["max_rel_swing_change"])


def bar(law):
    return TRAJECTORY_BAR.get(law, METRIC_BAR.get(law, 5e-3))


def fail(message):
    sys.stderr.write(f"plot_integrator_study.py: error: {message}\n")
    sys.exit(2)


def read_study(path):
    try:
        with open(path, newline="", encoding="utf-8") as f:
            lines = f.read().splitlines()
    except OSError as e:
        fail(f"cannot read '{path}': {e.strerror}")
    header = [line[1:].strip() for line in lines if line.startswith("#")]
    rows = list(csv.DictReader(line for line in lines if not line.startswith("#")))
    if not rows:
        fail(f"'{path}' has no data rows")
    missing = [c for c in REQUIRED if c not in rows[0]]
    if missing:
        fail(f"'{path}' lacks the column(s) {', '.join(missing)}: not a cranebench_integrator_study CSV")
    return header, rows


def number(text):
    """float of a CSV field ('inf' included); None when empty or not a number."""
    try:
        return float(text)
    except (TypeError, ValueError):
        return None


def pyplot():
    """matplotlib with the headless Agg backend, imported only once the input has been read, so a bad
    CSV or --help does not wait for (or need) matplotlib."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from matplotlib.lines import Line2D
        from matplotlib.ticker import FuncFormatter, LogLocator
    except ImportError as e:  # an environment problem, not a plotting problem
        fail(f"{e}; run it with Debian's /usr/bin/python3 (python3-matplotlib, python3-numpy)")
    return plt, Line2D, FuncFormatter, LogLocator


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("csv", nargs="+",
                        help="CSVs written by cranebench_integrator_study --out (e.g. one per gain set)")
    parser.add_argument("--out", default="results/figures/integrator_study.png")
    parser.add_argument("--dpi", type=int, default=110)
    args = parser.parse_args()
    header, rows = [], []
    for path in args.csv:
        file_header, file_rows = read_study(path)
        header += file_header
        rows += file_rows
    plt, Line2D, FuncFormatter, LogLocator = pyplot()

    gains_list = list(dict.fromkeys(r["gains"] for r in rows))
    laws = [law for law in LAW_ORDER if any(r["law"] == law for r in rows)]
    laws += [law for law in dict.fromkeys(r["law"] for r in rows) if law not in laws]

    plotted = [r for r in rows if r["status"] == "ok" and number(r["cpu_s_per_100s_median"])
               is not None and accuracy(r) is not None]
    if not plotted:
        fail(f"'{args.csv}' has no row with status ok and a cost and an accuracy")
    plotted_ids = {id(r) for r in plotted}
    x_values = [number(r["cpu_s_per_100s_median"]) for r in plotted]
    x_low, x_high = min(x_values) / 1.6, max(x_values) * 1.6

    # The y range per law (its quantity and bar), over its gain sets: every finite positive value
    # and the bar, a decade of margin; the edges (no change, mismatch) sit just outside it.
    y_range = {}
    for law in laws:
        finite = [accuracy(r) for r in plotted if r["law"] == law]
        finite = [y for y in finite if 0 < y < math.inf] + [bar(law)]
        y_range[law] = (min(finite) / 10, max(finite) * 10)

    fig, axes = plt.subplots(len(gains_list), len(laws), squeeze=False, sharex=True, sharey="col",
                             figsize=(4.2 * len(laws), 3.8 * len(gains_list) + 1.2))
    for gi, gains in enumerate(gains_list):
        for li, law in enumerate(laws):
            ax = axes[gi][li]
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_xlim(x_low, x_high)
            y_low, y_high = y_range[law]
            ax.set_ylim(y_low / 3, y_high * 3)
            ax.axhline(bar(law), color="black", linestyle="--", linewidth=0.8)
            ax.grid(True, which="major", linewidth=0.3)
            cell = [r for r in rows if r["gains"] == gains and r["law"] == law]
            not_run = {}
            for r in cell:
                if id(r) in plotted_ids:
                    continue
                not_run[r["status"]] = not_run.get(r["status"], 0) + 1
            for r in cell:
                if id(r) not in plotted_ids:
                    continue
                x = number(r["cpu_s_per_100s_median"])
                y = accuracy(r)
                marker, colour = FAMILIES.get(r["family"], ("x", "black"))
                label = r["candidate"]
                if y == math.inf:
                    y_draw, face, label = y_high * 2, colour, label + " (mismatch)"
                    marker = "^"
                elif y <= 0:
                    y_draw, face = y_low / 2, "none"
                else:
                    y_draw, face = y, colour
                ax.scatter([x], [y_draw], marker=marker, s=28, facecolors=face,
                           edgecolors=colour, linewidths=1.0, zorder=3)
                ax.annotate(label, (x, y_draw), fontsize=5, xytext=(3, 2),
                            textcoords="offset points", color="0.25")
            title = f"{law} / {gains}"
            if not_run:
                title += "\n(not drawn: " + ", ".join(f"{n} {s}" for s, n in sorted(not_run.items())) + ")"
            ax.set_title(title, fontsize=8)
            if gi == len(gains_list) - 1:
                ax.set_xlabel("CPU s per 100 s run (median)", fontsize=8)
            if gi == len(gains_list) - 1 or gi == 0:
                ax.set_ylabel("max |dq| [m, rad]" if law in TRAJECTORY_BAR
                              else "max relative swing-metric change", fontsize=8)
            # Runs cost 0.1-10 s: one decade or two, so label 2 and 5 too, in plain seconds.
            ax.xaxis.set_minor_locator(LogLocator(subs=(2.0, 5.0)))
            ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
            ax.xaxis.set_minor_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
            ax.tick_params(labelsize=7)
            ax.tick_params(axis="x", which="minor", labelsize=6)
    handles = [Line2D([], [], marker=m, color=c, linestyle="none", label=f)
               for f, (m, c) in FAMILIES.items()]
    handles.append(Line2D([], [], color="black", linestyle="--",
                          label="the law's bar (1e-6, 1e-5; 0.1 %, 0.5 %)"))
    fig.legend(handles=handles, loc="upper center", ncol=len(handles), fontsize=8, frameon=False)
    footer = ("top edge: a swing metric null in one run and finite in the other (mismatch); bottom "
              "edge, hollow: no change.  " + ", ".join(os.path.basename(p) for p in args.csv) + ": " + " | ".join(header[:4]))
    fig.text(0.01, 0.005, footer, fontsize=5.5, wrap=True, va="bottom")
    fig.tight_layout(rect=(0, 0.04, 1, 0.95))
    out_dir = os.path.dirname(args.out)
    try:
        if out_dir:
            os.makedirs(out_dir, exist_ok=True)
        fig.savefig(args.out, dpi=args.dpi)
    except OSError as e:
        fail(f"cannot write '{args.out}': {e.strerror}")
    print(args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
