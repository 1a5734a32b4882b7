#!/usr/bin/python3
"""Regenerate the paper's Figs. 4-7 from a cranebench traces.h5 (never from a separate simulation).

    /usr/bin/python3 tools/plot_figures.py TRACES.h5 [--scenario harsh] [--out-dir results/figures]
                                           [--tag paper-saturated] [--dpi 110] [--max-points 5000]

Writes, for one scenario group /runs/<scenario>/ of the file:
  fig4_ship_motion_<tag>.png       ship roll and pitch [deg] (paper Fig. 4)
  fig5_trolley_swing_<tag>.png     x, y with their targets, delta, theta, swing magnitude (Fig. 5)
  fig6_switching_gains_<tag>.png   switching inputs u_sw (x, y), K* and K of the adaptive laws
                                   (Fig. 6)
  fig7_equivalent_psi_hat_<tag>.png  equivalent inputs u_eq (x, y) and Psi-hat (both) (Fig. 7)
and prints each written path. A failed run is never dropped: its samples are plotted (a marker at
the last one) and every figure carries "<controller>: FAILED at t = <t> s: <reason>"; the same
lines are printed on stdout.

Reads the file through python/cranebench_results (the project's reader of its outputs). Uses
Debian's python3-matplotlib / python3-h5py / python3-numpy, hence /usr/bin/python3.
Exit status: 0 figures written, 2 bad input (missing/unreadable file, missing scenario group,
no trace datasets).
"""
import argparse
import io
import math
import os
import sys
import textwrap

# The reader of cranebench's outputs, python/cranebench_results, beside this folder.
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir, "python"))

try:
    import numpy as np
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch
    from cranebench_results import ResultsError, UnknownNameError, open_traces
    from reportlib import controller_colours, controller_order
except ImportError as e:  # pragma: no cover - environment problem, not a figure problem
    sys.stderr.write(f"plot_figures.py: {e}; run it with Debian's /usr/bin/python3 "
                     "(python3-matplotlib, python3-h5py, python3-numpy)\n")
    sys.exit(2)

ADAPTIVE_LAWS = {"proposed-asmc", "zhu-khayati-asmc"}
WINDOW_TINTS = ["#d9e6f5", "#fbe3cf", "#e0f0dc", "#eadcf2"]
T_RED_LEVEL = "0.02rad"
T_RED_LEVEL_RAD = 0.02


class InputError(Exception):
    pass


# ----------------------------------------------------------------------------------------------
# Reading the traces (python/cranebench_results)


class Run:
    """One run of the figures: a cranebench_results Run with its colour; a dataset the run does
    not have (it failed before its first sample) reads as an empty array."""

    def __init__(self, run, colour):
        self.run = run
        self.name = run.controller
        self.colour = colour
        self.status = run.status
        self.reason = run.reason or ""
        self.failure_time = (float("nan") if run.failure_time_s is None
                             else float(run.failure_time_s))
        self.gains_name = run.gains_name or "?"
        self.version = run.version or "?"
        self.metrics = run.metrics
        self.scenario = run.scenario_config
        self.gains = run.gains

    @property
    def failed(self):
        return self.run.failed

    def has(self, dataset):
        return dataset in self.run.datasets()

    def data(self, dataset):
        """The dataset as a float array (N or N x k); an empty array when it is missing."""
        return self.run[dataset] if self.has(dataset) else np.zeros((0,), dtype=float)

    def column(self, dataset, name):
        """One named column of a dataset (by its `columns` attribute); empty when missing."""
        if not self.has(dataset):
            return np.zeros((0,), dtype=float)
        try:
            return self.run.column(dataset, name)
        except UnknownNameError as e:
            raise InputError(str(e)) from None

    def unit(self, dataset, name):
        if not self.has(dataset):
            return ""
        try:
            return self.run.unit(dataset, name)
        except UnknownNameError:
            return self.run.units[dataset].split(",")[0].strip()

    @property
    def t(self):
        return self.run.t

    def failure_text(self):
        reason = self.reason or "(no reason recorded)"
        return f"{self.name}: FAILED at t = {fmt_time(self.failure_time)} s: {reason}"

    def legend_label(self):
        if not self.failed:
            return self.name
        n = len(self.t)
        return (f"{self.name}: FAILED at t = {fmt_time(self.failure_time)} s "
                f"({n} sample{'s' if n != 1 else ''})")


def fmt_time(t):
    if t is None or not math.isfinite(t):
        return "?"
    return f"{t:.4g}"


def load_runs(path, scenario):
    """(the open TracesFile, the scenario, its runs in controller order)."""
    try:
        traces = open_traces(path)
    except ResultsError as e:
        raise InputError(str(e)) from None
    try:
        available = traces.scenarios()
        if scenario is None:
            if len(available) != 1:
                raise InputError(f"{path}: holds {len(available)} scenarios, choose one with "
                                 f"--scenario; available: {', '.join(available) or '(none)'}")
            scenario = available[0]
        if scenario not in available:
            raise InputError(f"{path}: no scenario group /runs/{scenario}; available scenarios: "
                             f"{', '.join(available) or '(none)'}")
        selected = sorted(traces.select(scenario), key=lambda r: controller_order(r.controller))
        colours = controller_colours(r.controller for r in selected)
        runs = [Run(r, colours[r.controller]) for r in selected]
        if not any(r.has("t") and len(r.t) > 0 for r in runs):
            raise InputError(f"{path}: /runs/{scenario} has no trace datasets (written with "
                             "--trace-every 0?)")
    except BaseException:
        traces.close()
        raise
    return traces, scenario, runs


# ----------------------------------------------------------------------------------------------
# Helpers


def decimate(t, y, max_points):
    """Min/max decimation: per bucket keep the first, the minimum and the maximum sample, so
    chattering envelopes survive (a plain stride would alias them)."""
    n = len(t)
    if n <= max_points or max_points < 4:
        return t, y
    buckets = max(1, max_points // 3)
    size = int(math.ceil(n / buckets))
    pad = buckets * size - n
    yy = np.concatenate([y, np.full(pad, np.nan)]).reshape(buckets, size)
    finite = np.isfinite(yy)
    lo = np.where(finite, yy, np.inf).argmin(axis=1)
    hi = np.where(finite, yy, -np.inf).argmax(axis=1)
    base = np.arange(buckets) * size
    idx = np.concatenate([base, base + lo, base + hi, [n - 1]])
    idx = np.unique(idx[idx < n])
    return t[idx], y[idx]


def plot_series(ax, run, t, y, max_points, label=None, rank=0, **kw):
    """A run's line; a run with only a few samples (e.g. failed at t = 0) gets visible markers,
    and a failed run a cross at its last sample."""
    style = dict(color=run.colour, lw=0.8, alpha=0.9)
    style.update(kw)
    if len(t) == 0:
        ax.plot([], [], label=label, **style)
        return
    td, yd = decimate(t, y, max_points)
    if len(t) <= 3:
        ax.plot(td, yd, marker="o", ms=max(3, 6 - rank), label=label, clip_on=False, zorder=5,
                **style)
    else:
        ax.plot(td, yd, label=label, **style)
    if run.failed and np.isfinite(y[-1]):
        # Decreasing size by rank so coincident failures (both ASMCs at t = 0) stay visible.
        ax.plot([t[-1]], [y[-1]], marker="X", ms=max(4, 13 - 5 * rank), mec="black", mew=0.6,
                color=run.colour, ls="none", clip_on=False, zorder=6 + rank)


def choose_scale(ax, arrays, log_if_huge=False):
    """Linear unless the values span many decades (an ASMC's K = K* + beta(e^|sigma| - 1) is
    ~1e25 N at t = 0): then log (all positive) or symlog. log_if_huge: also log for positive
    values beyond 1e6 (a run that failed at t = 0 has one such sample). Returns the scale."""
    vals = [np.abs(a[np.isfinite(a)]) for a in arrays if a.size]
    vals = np.concatenate(vals) if vals else np.zeros(0)
    if vals.size == 0:
        return "linear"
    big = float(vals.max())
    typical = float(np.percentile(vals, 90))
    allpos = all((a[np.isfinite(a)] > 0).all() for a in arrays if a.size)
    if log_if_huge and allpos and big >= 1e6:
        ax.set_yscale("log")
        return "log"
    if big <= 1e3 * max(typical, 1e-300) or big < 1e3:
        return "linear"
    if allpos:
        ax.set_yscale("log")
        return "log"
    linthresh = max(typical, 1e-9)
    ax.set_yscale("symlog", linthresh=linthresh, linscale=1.0)
    return f"symlog (linear within ±{linthresh:.3g})"


def clip_outliers(ax, items, unit, include=()):
    """Linear axis limited to the bulk of the data when a short transient (an ASMC's first
    ~0.5 s, or a run that failed at t = 0 with a 1e25 N command) would flatten everything else.
    Off-scale samples are never hidden silently: the lines run off the edge, single samples get
    an edge marker, and the returned note (shown above the panel) gives each run's off-scale range
    and when it happened. items: (run, t, y) triples; include: values kept inside the limits
    (the actuator limit +-u_max, so a command off scale is one the actuator clips anyway).
    Returns "" when nothing is clipped."""
    pooled = [y[np.isfinite(y)] for _, _, y in items if y.size]
    pooled = np.concatenate(pooled) if pooled else np.zeros(0)
    if pooled.size < 20:
        return ""
    q_lo, q_hi = np.quantile(pooled, [0.01, 0.99])
    span = max(q_hi - q_lo, 1e-12 * max(abs(q_lo), abs(q_hi), 1.0), 1e-300)
    lo, hi = q_lo - 0.3 * span, q_hi + 0.3 * span
    for v in include:
        lo, hi = min(lo, 1.15 * v), max(hi, 1.15 * v)
    if pooled.max() - pooled.min() <= 4.0 * (hi - lo):
        return ""
    ax.set_ylim(lo, hi)
    parts = []
    for rank, (r, t, y) in enumerate(items):
        off = np.isfinite(y) & ((y > hi) | (y < lo))
        if not off.any():
            continue
        to, yo = t[off], y[off]
        if len(t) <= 3:
            for tt, yy in zip(to, yo):
                ax.plot([tt], [hi if yy > hi else lo], marker="^" if yy > hi else "v",
                        ms=max(4, 11 - 4 * rank),
                        color=r.colour, mec="black", mew=0.5, ls="none", clip_on=False, zorder=6)
        rng = (f"{yo.min():.3g}" if yo.min() == yo.max() else f"{yo.min():.3g}…{yo.max():.3g}")
        when = (f"t = {to[0]:.3g} s" if to[0] == to[-1] else f"t {to[0]:.3g}–{to[-1]:.3g} s")
        parts.append(f"{r.name} {rng} {unit} ({when})")
    if not parts:
        return ""
    lines = ["off scale: " + ";  ".join(parts[:2])]
    for i in range(2, len(parts), 2):
        lines.append("    " + ";  ".join(parts[i:i + 2]))
    return "\n".join(lines)


def panel_notes(ax, left="", right=""):
    """Notes above a panel, clear of the data: off-scale ranges on the left, remarks right."""
    if left:
        ax.set_title(left, loc="left", fontsize=7.5, color="#8b0000", pad=2)
    if right:
        ax.set_title(right, loc="right", fontsize=7.5, color="0.3", pad=2)


def window_starts(runs, duration):
    """Metric windows: starts from metrics_json (w0.start_s, w1.start_s, ...), else 0 and the
    payload pulses of the scenario JSON."""
    starts = set()
    for r in runs:
        for k, v in r.metrics.items():
            if k.startswith("w") and k.endswith(".start_s") and v is not None:
                starts.add(float(v))
    if not starts:
        starts.add(0.0)
        for r in runs:
            for p in r.scenario.get("disturbances", {}).get("payload_pulses", []):
                if "start_s" in p:
                    starts.add(float(p["start_s"]))
    starts = sorted(s for s in starts if s <= duration)
    return [(s, starts[i + 1] if i + 1 < len(starts) else duration) for i, s in enumerate(starts)]


def window_label(i, start, runs):
    if i == 0:
        return f"w{i}: after t = {start:g} s"
    pulses = [float(p.get("start_s", -1)) for r in runs[:1]
              for p in r.scenario.get("disturbances", {}).get("payload_pulses", [])]
    what = "impact" if any(abs(p - start) < 1e-9 for p in pulses) else "perturbation"
    return f"w{i}: after {what}, t = {start:g} s"


def shade_windows(ax, windows, runs, label=False):
    for i, (a, b) in enumerate(windows):
        ax.axvspan(a, b, color=WINDOW_TINTS[i % len(WINDOW_TINTS)], alpha=0.55, lw=0, zorder=0)
        if i > 0:
            ax.axvline(a, color="0.35", lw=0.8, ls="--", zorder=1)
        if label:
            ax.text(a + 0.005 * (windows[-1][1] - windows[0][0]), 1.0, window_label(i, a, runs),
                    transform=ax.get_xaxis_transform(), va="bottom", ha="left", fontsize=8,
                    color="0.25")


def scenario_duration(runs):
    for r in runs:
        d = r.scenario.get("simulation", {}).get("duration_s")
        if d is not None:
            return float(d)
    return max(float(r.t[-1]) for r in runs if len(r.t))


def force_limit(runs):
    lims = {r.gains.get("force_limit_N") for r in runs}
    lims = {x for x in lims if isinstance(x, (int, float)) and math.isfinite(x) and x > 0}
    return min(lims) if len(lims) == 1 else None


class Figure:
    """A stack of panels sharing t, with the controller legend on top and the failure box (and a
    provenance line) underneath."""

    def __init__(self, nrows, runs, title, path_note, panel_height=1.9, width=10.0,
                 legend_extra=None, legend_runs=None, legend_suffix=None, info_lines=()):
        self.runs = runs
        failures = [r.failure_text() for r in runs if r.failed]
        wrapped = []
        for line in failures:
            wrapped += textwrap.wrap(line, width=150, subsequent_indent="    ")
        handles = []
        for r in (legend_runs if legend_runs is not None else runs):
            handles.append(Line2D([], [], color=r.colour, lw=1.6,
                                  marker="X" if r.failed else None, mec="black", ms=7,
                                  label=r.legend_label() + (legend_suffix or {}).get(r.name, "")))
        handles += legend_extra or []
        longest = max((len(h.get_label()) for h in handles), default=0)
        ncol = min(len(handles), 3 if longest <= 42 else 2 if longest <= 66 else 1)
        legend_rows = int(math.ceil(len(handles) / ncol)) if handles else 0
        fail_in = 0.17 * len(wrapped) + 0.15 if wrapped else 0.0
        info_in = 0.155 * len(info_lines) + 0.15 if info_lines else 0.0
        foot_in = 0.30 + fail_in + info_in
        head_in = 0.40 + 0.17 * legend_rows
        height = nrows * panel_height + foot_in + head_in
        self.fig, axes = plt.subplots(nrows, 1, sharex=True, figsize=(width, height))
        self.axes = list(np.atleast_1d(axes))
        self.fig.suptitle(title, fontsize=11, y=1 - 0.12 / height, va="top")
        if handles:
            self.fig.legend(handles=handles, loc="upper center", ncol=ncol, fontsize=8.5,
                            frameon=False, bbox_to_anchor=(0.5, 1 - 0.34 / height),
                            borderaxespad=0.0, handlelength=2.2, columnspacing=1.6)
        if info_lines:
            self.fig.text(0.012, (0.30 + fail_in + info_in - 0.05) / height, "\n".join(info_lines),
                          ha="left", va="top", fontsize=8, color="0.1", family="monospace",
                          bbox=dict(boxstyle="round,pad=0.35", fc="white", ec="0.6", lw=0.6))
        if wrapped:
            self.fig.text(0.012, (0.30 + fail_in - 0.05) / height, "\n".join(wrapped),
                          ha="left", va="top", fontsize=8, color="#8b0000", family="monospace",
                          bbox=dict(boxstyle="round,pad=0.35", fc="#fff0f0", ec="#8b0000", lw=0.8))
        self.fig.text(0.012, 0.06 / height, path_note, ha="left", va="bottom", fontsize=7,
                      color="0.4")
        self.rect = (0, foot_in / height, 1, 1 - head_in / height)

    def save(self, path, dpi):
        for ax in self.axes:
            ax.grid(True, lw=0.4, alpha=0.5)
        self.axes[-1].set_xlabel("t [s]")
        self.fig.align_ylabels(self.axes)
        self.fig.tight_layout(rect=self.rect, h_pad=0.5, pad=0.6)
        tmp = os.path.join(os.path.dirname(path) or ".", "." + os.path.basename(path) + ".tmp")
        buf = io.BytesIO()
        self.fig.savefig(buf, dpi=dpi, format="png")
        plt.close(self.fig)
        with open(tmp, "wb") as out:
            out.write(small_png(buf.getvalue()))
        os.replace(tmp, path)
        print(path)


def small_png(data):
    """Antialiased dense lines make a truecolour PNG large; a 256-colour palette without
    dithering looks the same for line art and is ~3x smaller (commit-friendly). Falls back to
    matplotlib's own PNG when Pillow is missing."""
    try:
        from PIL import Image
    except ImportError:
        return data
    img = Image.open(io.BytesIO(data)).convert("RGB")
    pal = img.quantize(colors=256, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)
    out = io.BytesIO()
    pal.save(out, format="PNG", optimize=True)
    return out.getvalue() if out.tell() < len(data) else data


def note_not_adaptive(runs):
    fixed = [r for r in runs if r.name not in ADAPTIVE_LAWS]
    if not fixed:
        return ""
    parts = []
    for r in fixed:
        k = r.gains.get("k_smc_N")
        if r.name == "ngo-hong-smc" and isinstance(k, list):
            diag = ", ".join(f"{v:g}" for v in k)
            parts.append(f"{r.name}: not adaptive (fixed K_smc = diag({diag}) N)")
        else:
            parts.append(f"{r.name}: not adaptive")
    return "; ".join(parts)


# ----------------------------------------------------------------------------------------------
# The figures


def common_x(ax, duration):
    ax.set_xlim(0.0, duration)


def fig4(runs, ctx):
    """Ship roll and pitch: the scenario's ship motion (identical for every controller); taken
    from the run with the most samples."""
    src = max(runs, key=lambda r: len(r.t))
    others = [r for r in runs if r is not src and len(r.t)]
    mismatch = []
    for r in others:
        n = min(len(r.t), len(src.t))
        if not np.allclose(r.data("ship")[:n], src.data("ship")[:n], rtol=1e-9, atol=1e-12):
            mismatch.append(r.name)
    fg = Figure(2, runs, f"Fig. 4 — ship motion, scenario {ctx['scenario']} "
                f"(gains {ctx['gains']}; trace of {src.name})", ctx["note"], panel_height=2.2,
                legend_runs=[r for r in runs if r.failed],
                legend_extra=[Line2D([], [], color="black", lw=1.0,
                                     label="ship motion (scenario input, the same for every run)")])
    t = src.t
    for ax, col, sym in zip(fg.axes, ("roll", "pitch"), (r"roll $\phi$", r"pitch $\psi$")):
        y = np.degrees(src.column("ship", col))
        td, yd = decimate(t, y, ctx["max_points"])
        ax.plot(td, yd, color="black", lw=0.9)
        for r in others:
            if r.name in mismatch:
                tt = r.t
                ax.plot(*decimate(tt, np.degrees(r.column("ship", col)), ctx["max_points"]),
                        color=r.colour, lw=0.7, ls="--", label=f"{r.name} (differs)")
        ax.set_ylabel(f"{sym} [deg]")
        common_x(ax, ctx["duration"])
    if mismatch:
        print(f"warning: ship motion differs between runs ({', '.join(mismatch)})",
              file=sys.stderr)
    fg.save(os.path.join(ctx["out"], f"fig4_ship_motion_{ctx['tag']}.png"), ctx["dpi"])


def same_across_runs(runs, dataset):
    with_data = [r for r in runs if len(r.t)]
    ref = max(with_data, key=lambda r: len(r.t))
    for r in with_data:
        n = len(r.t)
        if not np.allclose(r.data(dataset)[:n], ref.data(dataset)[:n], rtol=1e-9, atol=1e-12):
            return False, ref
    return True, ref


def t_red_text(r, wi, window):
    """t_red of window wi from metrics_json: seconds after the window start, or "never"; for a
    failed run, whether the window was reached at all."""
    v = r.metrics.get(f"w{wi}.t_red_{T_RED_LEVEL}_s", None)
    if r.failed and math.isfinite(r.failure_time) and r.failure_time <= window[0] + 1e-12:
        return f"n/a (failed at t = {fmt_time(r.failure_time)} s)"
    s = "never" if v is None else f"{v:.2f} s"
    if r.failed:
        s += f" (failed at t = {fmt_time(r.failure_time)} s)"
    return s


def fig5(runs, ctx):
    windows = ctx["windows"]
    target_same, target_src = same_across_runs(runs, "target")
    extra = [Line2D([], [], color="black", ls=(0, (4, 2)), lw=1.0,
                    label="target $x_d$, $y_d$" + ("" if target_same else " (per run, dashed)"))]
    extra += [Patch(color=WINDOW_TINTS[i % len(WINDOW_TINTS)], alpha=0.8,
                    label=f"metric window {window_label(i, a, runs)}")
              for i, (a, b) in enumerate(windows)]
    # Swing-reduction time t_red(0.02 rad) per controller and window, from metrics_json (shown
    # under the panels; a marker on the swing panel where it is reached).
    lines = [f"swing-reduction time t_red({T_RED_LEVEL_RAD:g} rad) after each window start "
             "(metrics_json):"]
    for r in runs:
        parts = [f"w{i}: {t_red_text(r, i, w):<27}" for i, w in enumerate(windows)]
        lines.append(f"  {r.name:<17} " + "  ".join(parts).rstrip())
    fg = Figure(5, runs, f"Fig. 5 — trolley motion and payload swing, scenario {ctx['scenario']} "
                f"(gains {ctx['gains']})", ctx["note"], panel_height=1.85, legend_extra=extra,
                info_lines=lines)
    ax_x, ax_y, ax_d, ax_th, ax_s = fg.axes
    mp = ctx["max_points"]
    for ax in fg.axes:
        shade_windows(ax, windows, runs)
        common_x(ax, ctx["duration"])
    for k, r in enumerate(runs):
        t = r.t
        plot_series(ax_x, r, t, r.column("q", "x"), mp, rank=k)
        plot_series(ax_y, r, t, r.column("q", "y"), mp, rank=k)
        plot_series(ax_d, r, t, r.column("q", "delta"), mp, rank=k)
        plot_series(ax_th, r, t, r.column("q", "theta"), mp, rank=k)
        s = np.hypot(r.column("q", "delta"), r.column("q", "theta"))
        plot_series(ax_s, r, t, s, mp, rank=k)
        if not target_same:
            plot_series(ax_x, r, t, r.column("target", "x_d"), mp, ls=(0, (4, 2)))
            plot_series(ax_y, r, t, r.column("target", "y_d"), mp, ls=(0, (4, 2)))
    if target_same:
        tt = target_src.t
        for ax, col in ((ax_x, "x_d"), (ax_y, "y_d")):
            ax.plot(*decimate(tt, target_src.column("target", col), mp), color="black",
                    ls=(0, (4, 2)), lw=1.0, zorder=4)
    for ax in (ax_d, ax_th):
        for sgn in (1, -1):
            ax.axhline(sgn * T_RED_LEVEL_RAD, color="0.2", lw=0.6, ls=":", zorder=2)
    ax_s.axhline(T_RED_LEVEL_RAD, color="0.2", lw=0.8, ls=":", zorder=2)
    ax_s.text(ctx["duration"], T_RED_LEVEL_RAD, f" {T_RED_LEVEL_RAD:g} rad", va="center",
              ha="left", fontsize=7.5, color="0.2")
    sarr = [np.hypot(r.column("q", "delta"), r.column("q", "theta")) for r in runs]
    if any(a.size and np.nanmax(a) > 0 for a in sarr):
        ax_s.set_yscale("log")
        # Floor at a quarter of the threshold: a planar swing passes through s = 0 twice per
        # period, and those dips are not what t_red measures.
        top = max(np.nanmax(a) for a in sarr if a.size)
        ax_s.set_ylim(T_RED_LEVEL_RAD / 4, max(2 * top, 2 * T_RED_LEVEL_RAD))
    ax_x.set_ylabel(f"x [{target_src.unit('q', 'x')}]")
    ax_y.set_ylabel(f"y [{target_src.unit('q', 'y')}]")
    ax_d.set_ylabel(r"$\delta$ [rad]")
    ax_th.set_ylabel(r"$\theta$ [rad]")
    ax_s.set_ylabel("swing\n" + r"$\sqrt{\delta^2+\theta^2}$ [rad]")
    for k, r in enumerate(runs):
        for i, (a, b) in enumerate(windows):
            v = r.metrics.get(f"w{i}.t_red_{T_RED_LEVEL}_s")
            if v is not None:
                ax_s.axvline(a + v, color=r.colour, lw=1.2, ls="-.", zorder=3)
                ax_s.annotate(f"t_red {v:.1f} s", (a + v, 0.97 - 0.13 * k),
                              xycoords=("data", "axes fraction"), xytext=(3, 0),
                              textcoords="offset points", color=r.colour, fontsize=7, ha="left",
                              va="top", zorder=8,
                              bbox=dict(fc="white", ec="none", alpha=0.8, pad=0.5))
    fg.save(os.path.join(ctx["out"], f"fig5_trolley_swing_{ctx['tag']}.png"), ctx["dpi"])


def limit_lines(ax, ulim):
    if ulim is None:
        return
    for sgn in (1, -1):
        ax.axhline(sgn * ulim, color="0.25", lw=0.6, ls=":", zorder=2)


def scale_note(ax, scale):
    if scale != "linear":
        ax.text(0.995, 0.03, f"{scale} scale", transform=ax.transAxes, ha="right", va="bottom",
                fontsize=7, color="0.35")


def fig6(runs, ctx):
    ulim = force_limit(runs)
    extra = []
    if ulim is not None:
        extra.append(Line2D([], [], color="0.25", ls=":", lw=0.8,
                            label=f"±u_max = {ulim:g} N (applied u saturates)"))
    fg = Figure(4, runs, f"Fig. 6 — switching inputs and adaptive gains, scenario "
                f"{ctx['scenario']} (gains {ctx['gains']})", ctx["note"], panel_height=2.0,
                legend_extra=extra)
    ax_ux, ax_uy, ax_ks, ax_k = fg.axes
    mp = ctx["max_points"]
    for ax in fg.axes:
        shade_windows(ax, ctx["windows"], runs)
        common_x(ax, ctx["duration"])
    adaptive = [r for r in runs if r.name in ADAPTIVE_LAWS]
    for ax, col, lab in ((ax_ux, "ux", r"$u_{sw,x}$"), (ax_uy, "uy", r"$u_{sw,y}$")):
        unit = runs[0].unit("u_sw", col) or "N"
        items = [(r, r.t, r.column("u_sw", col)) for r in runs]
        for k, (r, t, y) in enumerate(items):
            plot_series(ax, r, t, y, mp, rank=k)
        limit_lines(ax, ulim)
        panel_notes(ax, clip_outliers(ax, items, unit, (ulim, -ulim) if ulim else ()))
        ax.set_ylabel(f"{lab} [{unit}]")
    for ax, ds, lab in ((ax_ks, "K_star", r"$K^*$"), (ax_k, "K", r"$K$")):
        arrays = [r.data(ds).reshape(-1) for r in adaptive]
        scale = choose_scale(ax, arrays, log_if_huge=(ds == "K"))
        for k, (r, y) in enumerate(zip(adaptive, arrays)):
            plot_series(ax, r, r.t, y, mp, rank=k)
        ax.set_ylabel(f"{lab} [{runs[0].unit(ds, ds) or 'N'}]")
        scale_note(ax, scale)
        if not adaptive:
            ax.text(0.5, 0.5, "no adaptive controller in this scenario", transform=ax.transAxes,
                    ha="center", va="center", fontsize=9, color="0.4")
    panel_notes(ax_ks, right=note_not_adaptive(runs))
    finals = []
    for r in adaptive:
        fk, mk = r.metrics.get("final_k_star_N"), r.metrics.get("max_k_N")
        finals.append(f"{r.name}: max K {mk:.3g} N, final K* {fk:.3g} N" if None not in (fk, mk)
                      else f"{r.name}: —")
    panel_notes(ax_k, right="from metrics_json: " + ";  ".join(finals) if finals else "")
    fg.save(os.path.join(ctx["out"], f"fig6_switching_gains_{ctx['tag']}.png"), ctx["dpi"])


def fig7(runs, ctx):
    ulim = force_limit(runs)
    extra = []
    if ulim is not None:
        extra.append(Line2D([], [], color="0.25", ls=":", lw=0.8,
                            label=f"±u_max = {ulim:g} N (applied u saturates)"))
    not_adapted = []
    for r in runs:
        ph, p = r.data("psi_hat"), r.data("psi")
        # Psi-hat = Psi at t = 0 for every law (e_Psi(0) = 0): only a longer trace tells.
        if len(r.t) >= 10 and ph.shape == p.shape and np.array_equal(ph, p, equal_nan=True):
            not_adapted.append(r.name)
    fg = Figure(4, runs, "Fig. 7 — equivalent inputs and estimate " + r"$\hat\Psi$" +
                f", scenario {ctx['scenario']} (gains {ctx['gains']})", ctx["note"],
                panel_height=2.0, legend_extra=extra,
                legend_suffix={n: r" ($\hat\Psi \equiv \Psi$: no adaptation)" for n in not_adapted})
    ax_ux, ax_uy, ax_p1, ax_p2 = fg.axes
    mp = ctx["max_points"]
    for ax in fg.axes:
        shade_windows(ax, ctx["windows"], runs)
        common_x(ax, ctx["duration"])
    for ax, col, lab in ((ax_ux, "ux", r"$u_{eq,x}$"), (ax_uy, "uy", r"$u_{eq,y}$")):
        unit = runs[0].unit("u_eq", col) or "N"
        items = [(r, r.t, r.column("u_eq", col)) for r in runs]
        for k, (r, t, y) in enumerate(items):
            plot_series(ax, r, t, y, mp, rank=k)
        limit_lines(ax, ulim)
        panel_notes(ax, clip_outliers(ax, items, unit, (ulim, -ulim) if ulim else ()))
        ax.set_ylabel(f"{lab} [{unit}]")
    for ax, col, lab in ((ax_p1, "psi_hat1", r"$\hat\Psi_1$"),
                         (ax_p2, "psi_hat2", r"$\hat\Psi_2$")):
        unit = runs[0].unit("psi_hat", col)
        items = [(r, r.t, r.column("psi_hat", col)) for r in runs]
        for k, (r, t, y) in enumerate(items):
            plot_series(ax, r, t, y, mp, rank=k)
        panel_notes(ax, clip_outliers(ax, items, unit))
        ax.set_ylabel(f"{lab} [{unit}]")
    fg.save(os.path.join(ctx["out"], f"fig7_equivalent_psi_hat_{ctx['tag']}.png"), ctx["dpi"])


# ----------------------------------------------------------------------------------------------


def main(argv=None):
    ap = argparse.ArgumentParser(
        description="Regenerate the paper's Figs. 4-7 from a cranebench traces.h5.")
    ap.add_argument("traces", help="traces.h5 written by `cranebench run`")
    ap.add_argument("--scenario", help="scenario group under /runs (default: the only one)")
    ap.add_argument("--out-dir", default="results/figures")
    ap.add_argument("--tag", help="file-name suffix (default: the runs' gain-set name)")
    ap.add_argument("--dpi", type=int, default=110)
    ap.add_argument("--max-points", type=int, default=5000,
                    help="min/max-decimate lines longer than this (default 5000)")
    args = ap.parse_args(argv)
    try:
        h5, scenario, runs = load_runs(args.traces, args.scenario)
    except (InputError, ResultsError) as e:
        print(f"plot_figures.py: {e}", file=sys.stderr)
        return 2
    with h5:
        gains = sorted({r.gains_name for r in runs})
        gains_text = gains[0] if len(gains) == 1 else "mixed: " + ", ".join(gains)
        tag = args.tag or (gains[0] if len(gains) == 1 else "mixed")
        if not tag or "/" in tag:
            print(f"plot_figures.py: bad --tag '{tag}'", file=sys.stderr)
            return 2
        try:
            os.makedirs(args.out_dir, exist_ok=True)
        except OSError as e:
            print(f"plot_figures.py: cannot create {args.out_dir}: {e}", file=sys.stderr)
            return 2
        duration = scenario_duration(runs)
        longest = max(runs, key=lambda r: len(r.t))
        dt = float(np.median(np.diff(longest.t))) if len(longest.t) > 1 else float("nan")
        note = (f"from {os.path.relpath(args.traces)} /runs/{scenario}/*  ·  cranebench "
                f"{longest.version}  ·  trace interval {dt * 1e3:.3g} ms  ·  lines with more "
                "than "
                f"{args.max_points} points min/max-decimated")
        for r in runs:
            if r.failed:
                n = len(r.t)
                print(f"{scenario}/{r.failure_text()} ({n} trace sample{'' if n == 1 else 's'})")
        ctx = dict(scenario=scenario, gains=gains_text, tag=tag, out=args.out_dir, dpi=args.dpi,
                   max_points=args.max_points, duration=duration, note=note,
                   windows=window_starts(runs, duration))
        try:
            fig4(runs, ctx)
            fig5(runs, ctx)
            fig6(runs, ctx)
            fig7(runs, ctx)
        except (InputError, ResultsError) as e:
            print(f"plot_figures.py: {e}", file=sys.stderr)
            return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
