#!/usr/bin/python3
"""results/FAIR_COMPARISON.md and its figures from the outputs of scripts/fair_comparison.sh.

    /usr/bin/python3 tools/fair_comparison_report.py OUT --cranebench BIN --out FILE.md
        [--laws L1,L2,...] [--seeds 1,2,3] [--gains-dir results/fair] [--smoke]
        [--figures-dir DIR] [--wall-time-s S] [--held-out-wall-time-s S] [--resamples N]
        [--seed N]

OUT (default layout of scripts/fair_comparison.sh) holds, for study s in {a, b}, each law and
each seed S: tune-<s>-<law>-seed<S>/ (`cranebench tune`: tune.json, tune-log.jsonl,
timing.json), scenarios-untuned/ and scenarios-<s>-<law>/ (`cranebench run harsh rig-harsh`),
mc-untuned/ and mc-<s>-<law>/ (the held-out Monte-Carlo sweep), map-untuned/, map-a/, map-b/ (the
payload mass x rope length grid). The study's result of a law is its best seed (the lowest J, a tie
to the first seed), whose gain set the script copied to GAINS_DIR/<s>-<law>.json. Every number of
the report is computed here from those files (metrics read through python/cranebench_results); the
gain sets are resolved by the binary (`cranebench validate --print-resolved`); the fixed text is
tools/templates/fair_comparison.md.in. The figures are drawn by tools/robustness_figures.py.

Statistics. A run's t_red(0.02 rad) of a window counts as the window's nominal length (window
start to the next start, the last to the end of the run) when the swing never stays below 0.02 rad
or the run failed (as in the tune objective), so every draw has a value and the medians of the laws
stay paired. The held-out objective J of a run is the tune objective's formula
(harness/tune/objective.hpp) with the tunes' own threshold, limits and weights, on that run alone
(R = 1); J of a set of runs with the same windows is the mean of its runs' J, so the Monte-Carlo's
mean J is the objective the tunes minimise, evaluated on the held-out draws. Medians and means come
with percentile-bootstrap 95 % confidence intervals: `--resamples` resamples (default 2000) of the
draws with replacement from numpy.random.default_rng(--seed) (default 13), the same generator state
for every statistic, so the report is the same on every run and a paired difference resamples
whole draws.

Convergence of a study's search (per law): the search runs in rounds (scripts/fair_comparison.sh,
tools/fair_rounds.py), round 1 from the study's start point, each later round the whole search
again from the best point so far with new seeds, until a round improves the best by less than
0.5 %. The result is the lowest J over every round and seed. Verdict "converged" when the last
round (a second round at least) moved the best by less than 0.5 % and its seeds' bests lie within
2 % of each other. Round 1 is shown as one search: J best per seed and their spread, the best
seed's best so far at 25/50/75/100 % of the budget (its tune log) and its gain over the last half.
A best point "on a bound" has a parameter within 1 % of either end of its search interval on the
search's own u-scale (linear or log); the report says which such bounds are physical limits, and
for the others reads the bound probes (OUT/probes-<s>-<law>.txt: J with that parameter moved past
the bound): "immaterial" when no probe beats the result by 0.5 %, "binding" otherwise.

Exit status: 0 written, 2 bad input (a missing or malformed output, draws that are not paired).
"""
import argparse
import itertools
import json
import math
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
LAWS = ("proposed-asmc", "zhu-khayati-asmc", "ngo-hong-smc", "lqr", "shaped-pd")
SMC = "ngo-hong-smc"
NO_SWING_FEEDBACK = "shaped-pd"  # the baseline that never reads the swing
STUDIES = ("a", "b")
GAIN_SETS = ("untuned", "a", "b")  # untuned: the shared retuned gain set
GAIN_SET_TEXT = {"untuned": "untuned (`retuned`)", "a": "tuned (a)", "b": "tuned (b)"}
T_RED = "t_red_0.02rad_s"
THRESHOLD_METRIC = {"0.02rad": "t_red_0.02rad_s", "0.05rad": "t_red_0.05rad_s",
                    "10pct": "t_red_10pct_s"}
WINDOWS = ("w0", "w1")  # from t = 0 and from the impact
WINDOW_TEXT = {"w0": "from t = 0 (w0)", "w1": "after the impact (w1)"}
TERMS = ("time_s", "chattering_s", "tracking_s", "failure_s")
TERM_TEXT = {"time_s": "swing", "chattering_s": "chattering", "tracking_s": "tracking",
             "failure_s": "failures"}
# The convergence verdict's rule and the bound flag's.
CONVERGED_LAST_HALF = 0.005  # relative improvement of the best seed over its last half budget
CONVERGED_SEED_SPREAD = 0.02  # (max - min) / min of the seeds' bests
CONVERGED_ROUND = 0.005  # a round that improves the best before it by less: the rounds converged
# (the same 0.5 % tools/fair_rounds.py stops the rounds at); also the margin by which a bound
# probe must beat the result for its bound to matter
TIE_J = 0.001  # training J within this (relative) of each other: a tie, said in the conclusion
BOUND_U = 0.01  # a parameter within this of 0 or 1 on the unit cube is on a bound
FRACTIONS = (0.25, 0.5, 0.75, 1.0)
# Bounds that are physical limits, not choices of the search: (key, side) -> (whether the bound's
# value is that limit, why). A best point on any other bound asks for a wider one.
PHYSICAL_BOUNDS = {
    ("k_star_initial_N", "min"): (lambda v: v == 0.0,
                                  "K*(0) >= the K* floor (0): the gain set refuses less"),
    ("kappa", "min"): (lambda v: v == 0.0,
                       "kappa >= 0 (0: no adaptive equivalent control): the gain set refuses less"),
    # K_smc [m/s^2] times Gamma^-1 (of the order of the crane's masses, > 1 kg) is the switching
    # force: from 100 m/s^2 on it exceeds the 50 N limit.
    ("k_smc_N", "max"): (lambda v: v >= 100.0,
                         "K_smc Gamma^-1 is beyond the 50 N force limit there: outside the "
                         "boundary layer the force saturates whatever K_smc is, and only "
                         "K_smc/Phi matters inside it"),
    # Condition (14), lambda3i / lambda2i > 0: lambda2 keeps lambda3's sign and cannot reach 0,
    # so a best point at the edge nearest 0 (|lambda2| <= 1e-3) stands for lambda2 -> 0.
    ("lambda2", "min"): (lambda v: 0.0 < v <= 1e-3,
                         "condition (14) asks lambda2 of lambda3's sign, so 0 is excluded: the "
                         "law wants the swing-rate term of the surface as small as it may be"),
    ("lambda2", "max"): (lambda v: -1e-3 <= v < 0.0,
                         "condition (14) asks lambda2 of lambda3's sign, so 0 is excluded: the "
                         "law wants the swing-rate term of the surface as small as it may be"),
    # A log scale cannot reach 0: its lower end stands for "no weight" where the weight is
    # negligible beside R = 1e-3 1/N^2 (the LQR's fixed R).
    ("q_integral_per_m2s2", "min"): (lambda v: v <= 1e-5,
                                     "the integral action is negligible there (the log scale "
                                     "cannot reach 0, none): the law wants no integral action"),
    ("q_velocity_s2_per_m2", "min"): (lambda v: v <= 1e-5,
                                      "the weight is negligible beside R there (the log scale "
                                      "cannot reach 0): the law wants no velocity weight"),
    ("q_angle_rate_s2_per_rad2", "min"): (lambda v: v <= 1e-5,
                                          "the weight is negligible beside R there (the log "
                                          "scale cannot reach 0): the law wants no swing-rate "
                                          "weight"),
}


# ---------------------------------------------------------------------------------------------
# Statistics


def window_names(record):
    """The windows of a run's metrics, in order: w0, w1, ..."""
    names, i = [], 0
    while f"w{i}.start_s" in record["metrics"]:
        names.append(f"w{i}")
        i += 1
    return names


def nominal_lengths(records, what):
    """{window: nominal length [s]} of runs that share their windows (one scenario, or every draw
    of a sweep): window start to the next start, the last to the end of the run, as the tune
    objective's L_ri. The run's end is the last window's end of the ok runs (a failed run's windows
    end at its failure), which must agree."""
    records = list(records)
    if not records:
        raise ReportError(f"{what}: no runs")
    names = window_names(records[0])
    starts = [records[0]["metrics"][f"{w}.start_s"] for w in names]
    for r in records:
        if window_names(r) != names or [r["metrics"][f"{w}.start_s"] for w in names] != starts:
            raise ReportError(f"{what}: run {r.get('name', r.get('point_name'))} has other "
                              "windows than the others")
    ends = {r["metrics"][f"{names[-1]}.end_s"] for r in records if r["status"] == "ok"}
    if len(ends) != 1:
        raise ReportError(f"{what}: the ok runs end at {sorted(ends) or 'nothing (none is ok)'}: "
                          "cannot tell the nominal length of the last window")
    bounds = starts + [ends.pop()]
    return {w: bounds[i + 1] - bounds[i] for i, w in enumerate(names)}


def window_t_red(record, window, length, metric=T_RED):
    """(value [s], never, failed) of a run's t_red in a window: the window's nominal `length` when
    the swing never stays below the threshold or the run failed."""
    if record["status"] != "ok":
        return length, False, True
    value = record["metrics"].get(f"{window}.{metric}")
    if value is None or not math.isfinite(value):
        return length, True, False
    return value, False, False


def finite(v):
    return v if v is not None and math.isfinite(v) else None


def chattering(record):
    """chattering_ux + chattering_uy [N/s] of an ok run (None when neither is known), else None."""
    if record["status"] != "ok":
        return None
    m = record["metrics"]
    x, y = finite(m.get("chattering_ux_N_per_s")), finite(m.get("chattering_uy_N_per_s"))
    return None if x is None and y is None else (x or 0.0) + (y or 0.0)


def tracking(record):
    """rms_tracking_error_after_5s_m [m] of an ok run, else None."""
    if record["status"] != "ok":
        return None
    return finite(record["metrics"].get("rms_tracking_error_after_5s_m"))


def max_force(record):
    """max(|u_x|, |u_y|) [N] of an ok run, else None."""
    if record["status"] != "ok":
        return None
    m = record["metrics"]
    return max(m["max_abs_ux_N"], m["max_abs_uy_N"])


class Objective:
    """The tune objective (harness/tune/objective.hpp) of the tunes' objective settings."""

    def __init__(self, settings):
        self.settings = settings
        if settings["threshold"] not in THRESHOLD_METRIC:
            raise ReportError(f"objective threshold {settings['threshold']!r} unknown")
        self.metric = THRESHOLD_METRIC[settings["threshold"]]
        self.c_lim = settings["chattering_limit_N_per_s"]
        self.e_lim = settings["tracking_limit_m"]
        self.w_c = settings["chattering_weight_s"]
        self.w_e = settings["tracking_weight_s"]
        self.w_f = settings["failure_weight_s"]

    @staticmethod
    def _penalty(weight, value):
        return 0.0 if weight == 0 else weight * value

    def score(self, runs):
        """{"objective_s", "time_s", "chattering_s", "tracking_s", "failure_s"} of the runs
        [(record, {window: nominal length})], the same sums as ScoreRunScores."""
        time_sum = chattering_sum = tracking_sum = 0.0
        windows = failed = 0
        for record, lengths in runs:
            for w, length in lengths.items():
                time_sum += window_t_red(record, w, length, self.metric)[0]
            windows += len(lengths)
            if record["status"] == "ok":
                c, e = chattering(record), tracking(record)
                chattering_sum += max(0.0, c / self.c_lim - 1.0) if c is not None else 0.0
                tracking_sum += max(0.0, e / self.e_lim - 1.0) if e is not None else 0.0
            else:
                failed += 1
        count = float(len(runs))
        s = {"time_s": time_sum / windows if windows else 0.0,
             "chattering_s": self._penalty(self.w_c, chattering_sum) / count,
             "tracking_s": self._penalty(self.w_e, tracking_sum) / count,
             "failure_s": self._penalty(self.w_f, failed) / count}
        s["objective_s"] = s["time_s"] + s["chattering_s"] + s["tracking_s"] + s["failure_s"]
        return s


def bootstrap(values, resamples, seed, statistic=np.median):
    """(statistic, low, high): the sample statistic (median by default, or np.mean) and its
    percentile-bootstrap 95 % interval, from `resamples` resamples with replacement drawn by
    numpy.random.default_rng(seed). The same seed and number of values give the same resamples,
    so two statistics over the same draws (e.g. two laws, or their paired differences) are
    resampled alike."""
    v = np.asarray(values, dtype=float)
    if v.ndim != 1 or v.size == 0:
        raise ReportError("bootstrap: no values")
    rng = np.random.default_rng(seed)
    index = rng.integers(0, v.size, size=(resamples, v.size))
    stats = statistic(v[index], axis=1)
    low, high = np.percentile(stats, [2.5, 97.5])
    return float(statistic(v)), float(low), float(high)


def bootstrap_median(values, resamples, seed):
    return bootstrap(values, resamples, seed, np.median)


def bootstrap_mean(values, resamples, seed):
    return bootstrap(values, resamples, seed, np.mean)


def paired(first, second, what):
    """The values of two {draw: value} maps in draw order; refuses maps of different draws."""
    if first.keys() != second.keys():
        only = sorted(set(first) ^ set(second))[:4]
        raise ReportError(f"{what}: the draws are not paired (e.g. {', '.join(map(str, only))} "
                          "in one only)")
    keys = sorted(first)
    return np.array([first[k] for k in keys]), np.array([second[k] for k in keys])


def ci_text(stat, digits=2):
    """value [low, high]; with 3 decimals (t_red's 1 ms) where 2 would show an interval that
    excludes 0 as [-0.00, -0.00]."""
    value, low, high = stat
    if digits == 2 and max(abs(value), abs(low), abs(high)) < 0.005 and (low > 0 or high < 0):
        digits = 3
    return f"{value:.{digits}f} [{low:.{digits}f}, {high:.{digits}f}]"


def markdown_table(header, rows, align=None):
    """A Markdown table; `align` one of 'l'/'r' per column (default: first left, others right)."""
    align = align or ["l"] + ["r"] * (len(header) - 1)
    lines = ["| " + " | ".join(header) + " |",
             "|" + "|".join(":---" if a == "l" else "---:" for a in align) + "|"]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


# ---------------------------------------------------------------------------------------------
# Convergence of the searches


def u_value(text):
    """A point's coordinate as the log writes it (a hex float) or a number."""
    return float.fromhex(text) if isinstance(text, str) else float(text)


def best_so_far(log_lines, budget):
    """{fraction: best J so far at evaluation ceil(fraction * budget)} from the evaluation lines
    of a tune log (a search that stopped earlier keeps its last best)."""
    by_index = {line["evaluation"]: line["best_s"] for line in log_lines}
    if not by_index:
        raise ReportError("a tune log without evaluations")
    last = max(by_index)
    out = {}
    for f in FRACTIONS:
        k = min(max(1, math.ceil(f * budget)), last)
        while k not in by_index:  # the log has every evaluation; be safe with gaps
            k -= 1
        out[f] = by_index[k]
    return out


def ties_text(templates, train, conv, study, laws):
    """The laws whose training J agree within TIE_J of each other (one sentence per group of two
    or more, in order of J), saying when their best runs also share every window's t_red."""
    order = sorted(laws, key=lambda law: (train[law], controller_order(law)))
    groups, group = [], [order[0]] if order else []
    for law in order[1:]:
        if abs(train[law] - train[group[0]]) <= TIE_J * abs(train[group[0]]):
            group.append(law)
        else:
            groups.append(group)
            group = [law]
    if group:
        groups.append(group)
    text = ""
    for g in (g for g in groups if len(g) > 1):
        t_red = [[tuple(round(t, 3) if t is not None else None for t in r["t_red_s"])
                  for r in conv[(study, law)]["tune"]["best"]["runs"]] for law in g]
        low, high = train[g[0]], train[g[-1]]
        text += templates.fill(
            "tie", laws=", ".join(f"`{law}`" for law in g), low=f"{low:.4f}", high=f"{high:.4f}",
            within=f"{100 * TIE_J:.1f}",
            same_t_red=templates.fill("same_t_red") if all(t == t_red[0] for t in t_red) else "")
    return text


def within_spread_text(templates, train, conv, study, laws):
    """The laws whose training J lie closer together than one search of theirs from other seeds:
    a pair is close when its J differ (relative to the lower) by less than the larger of the two
    laws' round-1 seed spreads, and the groups are the connected sets of close pairs, in order of
    J. Round 1's spread measures how far one search lands from seed to seed; the rounds narrow
    it but do not remove it (each later round starts from the best of the round before), so the
    order inside a group could change with another search path, and the held-out orders between
    its laws are as reproducible as the searches, not more."""
    by_j = sorted(laws, key=lambda law: (train[law], controller_order(law)))
    spread = {law: conv[(study, law)]["first"]["spread"] for law in laws}

    def close(a, b):
        low = min(train[a], train[b])
        return low and abs(train[a] - train[b]) / abs(low) < max(spread[a], spread[b])

    groups = []
    for law in by_j:
        joined = [g for g in groups if any(close(law, other) for other in g)]
        merged = [law] + [other for g in joined for other in g]
        groups = [g for g in groups if g not in joined] + [merged]
    text = ""
    for g in sorted((sorted(g, key=by_j.index) for g in groups if len(g) > 1),
                    key=lambda g: by_j.index(g[0])):
        widest = max(g, key=lambda law: (spread[law], -by_j.index(law)))
        text += templates.fill(
            "within_spread",
            laws=", ".join(f"`{law}` {train[law]:.4f}" for law in g),
            spread=f"{100 * spread[widest]:.2f}", widest=f"`{widest}`")
    return text


def bounds_hit(parameters, u):
    """[(parameter name, "min" | "max", bound value, u)] of the coordinates within BOUND_U of a
    bound of the unit cube."""
    hits = []
    for p, x in zip(parameters, u):
        if x <= BOUND_U:
            hits.append((p["name"], "min", p["min"], x))
        elif x >= 1.0 - BOUND_U:
            hits.append((p["name"], "max", p["max"], x))
    return hits


def physical_reason(name, side, value):
    """Why a bound is a physical limit, or None when it is the search's choice."""
    rule = PHYSICAL_BOUNDS.get((name.split("/")[0], side))
    return rule[1] if rule and rule[0](value) else None


def search_stats(seed_runs):
    """One round of a study's search of one law, from its seeds' runs
    {seed: {"tune": tune.json, "log": [evaluation lines]}}: the per-seed bests, the best seed, its
    best so far at FRACTIONS of the budget, the single search's verdict and its reasons (the best
    moved by less than CONVERGED_LAST_HALF over the last half of the budget, the seeds agree
    within CONVERGED_SEED_SPREAD), the bound flags."""
    seeds = list(seed_runs)
    bests = {s: seed_runs[s]["tune"]["best"]["objective_s"] for s in seeds}
    best_seed = min(seeds, key=lambda s: (bests[s], seeds.index(s)))
    t = seed_runs[best_seed]["tune"]
    budget = t["budget_evaluations"]
    so_far = best_so_far(seed_runs[best_seed]["log"], budget)
    low = bests[best_seed]
    spread = (max(bests.values()) - low) / abs(low) if low else 0.0
    last_half = (so_far[0.5] - so_far[1.0]) / abs(so_far[1.0]) if so_far[1.0] else 0.0
    reasons = []
    if last_half >= CONVERGED_LAST_HALF:
        reasons.append(f"the best improved by {100 * last_half:.2f} % over the last half of the "
                       "budget")
    if len(seeds) < 2:
        reasons.append("one seed: no spread")
    elif spread >= CONVERGED_SEED_SPREAD:
        reasons.append(f"the seeds' bests spread by {100 * spread:.2f} %")
    u = [u_value(x) for x in t["best"]["u"]]
    hits = bounds_hit(t["parameters"], u)
    # Did the global stage explore: its best against the start point (the issue of a stage whose
    # population never left its random initial points), for the best seed and counted over all.
    def global_stage(run):
        j = [line["objective_s"] for line in run["log"]
             if line.get("stage") == "global" and line.get("objective_s") is not None]
        best_j = min(j) if j else None
        start = run["tune"].get("start", {}).get("objective_s")
        return best_j, best_j is not None and start is not None and best_j < start

    global_best, global_beat_start = global_stage(seed_runs[best_seed])
    beat = sum(global_stage(r)[1] for r in seed_runs.values())
    return {"global_best": global_best,
            "global_beat_start": global_beat_start,
            "seeds": seeds, "bests": bests, "best_seed": best_seed, "budget": budget,
            "evaluations": t["evaluations"], "found_at": t["best"]["evaluation"],
            "stopped_by": t["stopped_by"], "so_far": so_far, "last_half": last_half,
            "spread": spread, "converged": not reasons, "reasons": reasons, "hits": hits,
            "tune": t, "folder": seed_runs[best_seed].get("folder"), "global_beats": beat,
            "total_evaluations": sum(r["tune"]["evaluations"] for r in seed_runs.values())}


def convergence(rounds, probes=None):
    """The convergence of one study's search of one law over its rounds (a list, round 1 first,
    of {seed: run} as search_stats takes): round 1 from the study's start point, each later round
    the whole search again from the best so far with new seeds (scripts/fair_comparison.sh). The
    result is the lowest J over every round (a tie to the earlier round); the verdict "converged"
    when a round after the first improved the best before it by less than CONVERGED_ROUND and its
    seeds lie within CONVERGED_SEED_SPREAD of each other: a whole further search, from the best
    point and with new seeds, no longer moves it. probes: {(parameter, side): [(value, J)]}, J
    past each bound the result lies on (the bound probes)."""
    per_round = [search_stats(r) for r in rounds]
    incumbents, best = [], None
    for i, st in enumerate(per_round):
        low = st["bests"][st["best_seed"]]
        if best is None or low < best[0]:
            best = (low, i)
        incumbents.append(best[0])
    result = per_round[best[1]]
    reasons = []
    gain = None
    if len(rounds) < 2:
        reasons.append("one round: no further search from its best point")
    else:
        last = per_round[-1]
        gain = (incumbents[-2] - incumbents[-1]) / abs(incumbents[-1]) if incumbents[-1] else 0.0
        if gain >= CONVERGED_ROUND:
            reasons.append(f"round {len(rounds)}, the last, still improved the best by "
                           f"{100 * gain:.2f} %")
        if len(last["seeds"]) < 2:
            reasons.append("one seed: no spread")
        elif last["spread"] >= CONVERGED_SEED_SPREAD:
            reasons.append(f"the last round's seeds spread by {100 * last['spread']:.2f} %")
    probes = probes or {}
    flags = []  # the bound flags that are neither physical nor shown immaterial by the probes
    for name, side, value, _ in result["hits"]:
        if physical_reason(name, side, value):
            continue
        if (name, side) not in probes:
            flags.append(name)  # not probed
            continue
        points = probes[(name, side)]  # empty: the gain set refused every point past the end
        if points and min(j for _, j in points) < best[0] * (1.0 - CONVERGED_ROUND):
            flags.append(name)
    return {**result, "rounds": per_round, "incumbents": incumbents, "best_round": best[1] + 1,
            "round_gain": gain, "converged": not reasons, "reasons": reasons, "probes": probes,
            "open_bounds": flags, "first": per_round[0],
            "total_evaluations": sum(st["total_evaluations"] for st in per_round)}


def round_seed(rnd, seed):
    """The seed of round rnd (1, 2, ...) for a round-1 seed, as scripts/fair_comparison.sh runs
    it: the seed itself in round 1, 1000 (rnd - 1) + seed after."""
    return str((1000 * (rnd - 1) if rnd > 1 else 0) + int(seed))


def round_folder(out, study, law, rnd, seed):
    """OUT/tune-<study>-<law>[-r<rnd>]-seed<round seed>: one seed's tune of a round."""
    tag = "" if rnd == 1 else f"-r{rnd}"
    return os.path.join(out, f"tune-{study}-{law}{tag}-seed{round_seed(rnd, seed)}")


def read_rounds(out, study, law, seeds):
    """[{seed: {"tune", "log", "folder"}}, ...], round 1 first: the rounds of a study's search of
    one law, their number from OUT/rounds-<study>-<law>.txt (written by the script after them)."""
    path = os.path.join(out, f"rounds-{study}-{law}.txt")
    try:
        with open(path, encoding="utf-8") as f:
            n = int(f.read().strip())
    except (OSError, ValueError) as e:
        raise ReportError(f"{path}: cannot read the number of search rounds ({e})")
    rounds = []
    for rnd in range(1, n + 1):
        runs = {}
        for seed in seeds:
            rs = round_seed(rnd, seed)
            folder = round_folder(out, study, law, rnd, seed)
            t = read_json(os.path.join(folder, "tune.json"))
            if not t["complete"]:
                raise ReportError(f"{folder}/tune.json: the tune did not finish "
                                  f"(stopped by {t['stopped_by']})")
            if str(t["search"]["seed"]) != rs:
                raise ReportError(f"{folder}/tune.json: seed {t['search']['seed']}, not {rs}")
            runs[rs] = {"tune": t, "log": read_tune_log(os.path.join(folder, "tune-log.jsonl")),
                        "folder": folder}
        rounds.append(runs)
    return rounds


def read_probes(out, study, law):
    """{(parameter, side): [(value, J)]} from OUT/probes-<study>-<law>.txt ("FOLDER PARAMETER
    SIDE VALUE" per probe, each folder a one-evaluation tune in OUT/probes/, "... refused" for a
    point the gain set refuses, which has no J); no file: no probes."""
    path = os.path.join(out, f"probes-{study}-{law}.txt")
    probes = {}
    if not os.path.exists(path):
        return probes
    with open(path, encoding="utf-8") as f:
        for line in f:
            if not line.strip():
                continue
            folder, name, side, value, *refused = line.split()
            if refused:  # the gain set refuses the point: a limit of the law, no J
                probes.setdefault((name, side), [])
                continue
            folder = os.path.join(out, "probes", os.path.basename(folder))
            j = read_json(os.path.join(folder, "tune.json"))["start"]["objective_s"]
            probes.setdefault((name, side), []).append((float(value), j))
    return probes


def read_tune_log(path):
    """The evaluation lines of a tune-log.jsonl (its first line is the header)."""
    lines = []
    try:
        with open(path, encoding="utf-8") as f:
            for number, text in enumerate(f, 1):
                if not text.strip():
                    continue
                try:
                    line = json.loads(text)
                except ValueError:
                    raise ReportError(f"{path}:{number}: not JSON") from None
                if "evaluation" in line:
                    lines.append(line)
    except OSError as e:
        raise ReportError(f"{path}: cannot be read ({e.strerror})") from None
    return lines


# ---------------------------------------------------------------------------------------------
# The Monte-Carlo


class MonteCarlo:
    """The paired held-out Monte-Carlo of one gain set: per law, per draw (point index) the
    t_red of each window, the held-out objective and its terms, never and failed flags, chattering,
    tracking error and max force."""

    def __init__(self, records, what, objective):
        """records: (run record, the file it comes from) pairs, every law of one gain set."""
        self.what = what
        self.objective = objective
        self.lengths = nominal_lengths([r for r, _ in records], what)
        self.draws = {}       # law -> {point: {window: t_red}}
        self.scores = {}      # law -> {point: objective terms}
        self.axis_values = {}  # point -> axis values (the draw), the same for every law
        self.counts = {}      # law -> {"never.w0": n, ..., "failed": n, "tracking": n}
        self.chattering = {}  # law -> [N/s] of ok runs
        self.force = {}       # law -> [N] of ok runs
        self.tracking = {}    # law -> [m] of ok runs
        for r, path in records:
            self.add(r, path)
        for law in self.draws:
            if self.draws[law].keys() != self.axis_values.keys():
                raise ReportError(f"{what}: {law} has {len(self.draws[law])} of the "
                                  f"{len(self.axis_values)} draws: not paired")

    @classmethod
    def read(cls, folders, what, objective):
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
        return cls(records, what, objective)

    def add(self, r, path):
        law, point = r["controller"], r["point"]
        values = json.dumps(r["axis_values"], sort_keys=True)
        if self.axis_values.setdefault(point, values) != values:
            raise ReportError(f"{path}: point {r['point_name']} has other axis values than the "
                              f"same point of the other laws of {self.what}: not paired")
        if point in self.draws.setdefault(law, {}):
            raise ReportError(f"{path}: {law} runs point {r['point_name']} twice")
        counts = self.counts.setdefault(
            law, {"failed": 0, "tracking": 0, **{f"never.{w}": 0 for w in WINDOWS}})
        self.draws[law][point] = {}
        for w in WINDOWS:
            value, never, failed = window_t_red(r, w, self.lengths[w], self.objective.metric)
            self.draws[law][point][w] = value
            counts[f"never.{w}"] += never
        self.scores.setdefault(law, {})[point] = self.objective.score([(r, self.lengths)])
        counts["failed"] += r["status"] != "ok"
        if r["status"] == "ok":
            self.chattering.setdefault(law, []).append(chattering(r))
            self.force.setdefault(law, []).append(max_force(r))
            e = tracking(r)
            if e is not None:
                self.tracking.setdefault(law, []).append(e)
                counts["tracking"] += e > self.objective.e_lim

    def values(self, law, window):
        """{draw: value} of a window's t_red, or of an objective term ("objective_s", ...)."""
        if window in WINDOWS:
            return {p: d[window] for p, d in self.draws[law].items()}
        return {p: s[window] for p, s in self.scores[law].items()}


def mc_stats(mcs, resamples, seed):
    """{(gain set, law): statistics} of the Monte-Carlos: per window the t_red median with its
    interval; the objective J and each term as median and mean with intervals; chattering median,
    largest force, tracking error median."""
    stats = {}
    for g, mc in mcs.items():
        for law in mc.draws:
            s = {w: bootstrap_median(list(mc.values(law, w).values()), resamples, seed)
                 for w in WINDOWS}
            for term in ("objective_s",) + TERMS:
                v = list(mc.values(law, term).values())
                s[f"{term}.median"] = bootstrap_median(v, resamples, seed)
                s[f"{term}.mean"] = bootstrap_mean(v, resamples, seed)
            ok = [c for c in mc.chattering.get(law, []) if c is not None]
            s["chattering"] = bootstrap_median(ok, resamples, seed) if ok else None
            s["force_max"] = max(mc.force.get(law, [float("nan")]))
            e = mc.tracking.get(law, [])
            s["tracking_median"] = float(np.median(e)) if e else None
            s["counts"] = mc.counts[law]
            s["draws"] = len(mc.draws[law])
            stats[(g, law)] = s
    return stats


def mc_rows(mcs, stats):
    """The Monte-Carlo's t_red table, one row per (gain set, law)."""
    rows = []
    for g, mc in mcs.items():
        for law in sorted(mc.draws, key=controller_order):
            s, c = stats[(g, law)], mc.counts[law]
            rows.append([GAIN_SET_TEXT[g], f"`{law}`", s["draws"], ci_text(s["w0"]),
                         c["never.w0"], ci_text(s["w1"]), c["never.w1"], c["failed"],
                         ci_text(s["chattering"], 0) if s["chattering"] else "–",
                         f"{s['force_max']:.1f}"])
    return rows


def j_rows(mcs, stats, e_lim):
    """The Monte-Carlo's held-out objective table, one row per (gain set, law): J median and mean
    with intervals, each term's median / mean, the tracking error median and how many draws
    exceed the tracking limit."""
    rows = []
    for g, mc in mcs.items():
        for law in sorted(mc.draws, key=controller_order):
            s = stats[(g, law)]
            terms = [f"{s[f'{t}.median'][0]:.3g} / {s[f'{t}.mean'][0]:.3g}" for t in TERMS]
            rows.append([GAIN_SET_TEXT[g], f"`{law}`", ci_text(s["objective_s.median"]),
                         ci_text(s["objective_s.mean"]), *terms,
                         "–" if s["tracking_median"] is None
                         else f"{1000 * s['tracking_median']:.1f}",
                         f"{s['counts']['tracking']} / {s['draws']}"])
    return rows


def law_pairs(laws):
    """Every pair of laws, in the laws' order."""
    ordered = sorted(laws, key=controller_order)
    return list(itertools.combinations(ordered, 2))


def difference_stats(first, second, key, what, resamples, seed, stats):
    """Paired differences first − second per draw of t_red per window and of J: median with its
    interval, and the draws where the first is lower (faster) and higher."""
    for w in WINDOWS + ("objective_s",):
        a, b = paired(first.values(key[1], w), second.values(key[2], w), what)
        d = a - b
        stats[(*key, w)] = bootstrap_median(d, resamples, seed)
        stats[(*key, w, "faster")] = int(np.sum(d < 0))
        stats[(*key, w, "slower")] = int(np.sum(d > 0))
        stats[(*key, w, "draws")] = int(d.size)


def difference_rows(mcs, laws, resamples, seed):
    """Rows of the paired differences: within each gain set every pair of laws, then each law
    tuned against itself untuned. A difference is first − second per draw (negative: the first is
    faster / scores lower); "lower / higher" the draws where the first is strictly lower and
    strictly higher (the rest tie)."""
    rows, stats = [], {}

    def row(label, first, second, key):
        difference_stats(first, second, key, label, resamples, seed, stats)
        cells = [label]
        for w in WINDOWS + ("objective_s",):
            cells += [ci_text(stats[(*key, w)]),
                      f"{stats[(*key, w, 'faster')]} / {stats[(*key, w, 'slower')]}"]
        rows.append(cells)

    for g, mc in mcs.items():
        for first, second in law_pairs(laws):
            if first in mc.draws and second in mc.draws:
                row(f"{GAIN_SET_TEXT[g]}: `{first}` − `{second}`", mc, mc, (g, first, second))
    for g in ("a", "b"):
        if g in mcs and "untuned" in mcs:
            for law in sorted(laws, key=controller_order):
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


def flat_gains(gains):
    """A tune's gains {key: value}, a loaded law's section ({"lqr": {...}}) flattened."""
    flat = {}
    for key, v in gains.items():
        if isinstance(v, dict):
            flat.update(v)
        else:
            flat[key] = v
    return flat


def gains_text(gains):
    """The searched gains of a tune's best point, e.g. `alpha` 2.1, `kappa` (3.2, 0.41)."""
    parts = []
    gains = flat_gains(gains)
    for key in sorted(gains):
        v = gains[key]
        parts.append(f"`{key}` " + (f"({number(v[0])}, {number(v[1])})" if isinstance(v, list)
                                    else number(v)))
    return ", ".join(parts)


def ranking(values):
    """Laws lowest first, as text: `a` < `b` = `c` (= for exactly equal values)."""
    laws = sorted(values, key=lambda k: (values[k], k))
    text = f"`{laws[0]}`" if laws else ""
    for before, law in zip(laws, laws[1:]):
        text += (" = " if values[law] == values[before] else " < ") + f"`{law}`"
    return text


def order(values):
    return sorted(values, key=lambda k: (values[k], k))


def terms_text(score, digits=3):
    """J = swing + chattering + tracking + failures, e.g. 1.52 (1.52 + 0 + 0 + 0)."""
    return (f"{score['objective_s']:.{digits}g} (" +
            " + ".join(f"{score[t]:.{digits}g}" for t in TERMS) + ")")


def run_figure(args):
    command = [sys.executable, os.path.join(TOOLS_DIR, "robustness_figures.py"), *args]
    done = subprocess.run(command, capture_output=True, text=True)
    if done.returncode != 0:
        raise ReportError(f"{' '.join(command)}: exit {done.returncode}: {done.stderr.strip()}")


def figures(out, figures_dir, laws):
    """The Pareto figure of the held-out Monte-Carlo and the robustness maps (one colour scale
    over the three maps). Returns the file names written, by role."""
    names = {"pareto": "fair_pareto_monte_carlo.png", "pareto-w1": "fair_pareto_monte_carlo_w1.png"}
    inputs = ["--input", f"untuned={out}/mc-untuned"]
    for s in STUDIES:
        for law in laws:
            inputs += ["--input", f"tuned ({s})={out}/mc-{s}-{law}"]
    run_figure(["pareto", *inputs, "--per", "input",
                "--out", os.path.join(figures_dir, names["pareto"])])
    run_figure(["pareto", *inputs, "--per", "input", "--metric", f"w1.{T_RED}",
                "--out", os.path.join(figures_dir, names["pareto-w1"])])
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
# The tables of the searches


def convergence_rows(conv, laws):
    rows = []
    for s in STUDIES:
        for law in laws:
            c = conv[(s, law)]
            first = c["first"]
            t = first["tune"]
            population = t["search"]["global"].get("population") or "NLopt default"
            per_seed = ", ".join(f"{seed}: {first['bests'][seed]:.4f}" for seed in first["seeds"])
            so_far = " / ".join(f"{first['so_far'][f]:.4f}" for f in FRACTIONS)
            if first["global_best"] is None:
                global_text = "–"
            else:
                global_text = f"{first['global_best']:.4f}" + (
                    "" if first["global_beat_start"] else " (not below the start)")
            rounds = " → ".join(f"{j:.4f}" for j in c["incumbents"])
            beats = ", ".join(f"{st['global_beats']}/{len(st['seeds'])}"
                              for st in c["rounds"][1:]) or "–"
            gain = "–" if c["round_gain"] is None else f"{100 * c['round_gain']:.2f} %"
            verdict = "converged" if c["converged"] else "**not converged**: " + "; ".join(
                c["reasons"])
            rows.append([s, f"`{law}`", len(t["parameters"]),
                         f"{t['search']['global']['evaluations']} / {population}", global_text,
                         per_seed, f"{100 * first['spread']:.2f} %", so_far,
                         f"{100 * first['last_half']:.2f} %", rounds, beats, gain,
                         str(c["total_evaluations"]),
                         f"{c['best_round']} / {c['best_seed']} / {c['found_at']}", verdict])
    return rows


def bound_text(c):
    """The bound flags of a study's best point, each with whether the limit is physical or, by
    the bound probes, immaterial."""
    if not c["hits"]:
        return "none"
    best = c["tune"]["best"]["objective_s"]
    parts = []
    for name, side, value, u in c["hits"]:
        why = physical_reason(name, side, value)
        head = f"`{name}` at its {side} {number(value)} (u = {u:.3f}): "
        points = c["probes"].get((name, side))
        if why:
            parts.append(head + f"physical ({why})")
        elif points is None:
            parts.append(head + "**not physical, not probed: widen it**")
        elif not points:
            parts.append(head + "a limit of the law: the gain set refuses every probe past it")
        else:
            v, j = min(points, key=lambda p: (p[1], abs(p[0] - value)))
            far = max(points, key=lambda p: abs(p[0] - value))[0]
            change = f"{100 * (j - best) / best:+.2f} %"
            if name in c["open_bounds"]:
                parts.append(head + f"**binding**: past it J reaches {j:.4f} s ({change}) at "
                             f"{number(v)}: widen it")
            else:
                parts.append(head + f"immaterial: on {len(points)} points past it, up to "
                             f"{number(far)}, the lowest J is {j:.4f} s ({change} against the "
                             f"result, at {number(v)})")
    return "; ".join(parts)


def tuned_rows(conv, laws):
    rows = []
    for s in STUDIES:
        for law in laws:
            c = conv[(s, law)]
            t = c["tune"]
            start = c["first"]["tune"]["start"]  # round 1's: the study's start point
            rows.append([s, f"`{law}`", f"{start['objective_s']:.4f}",
                         terms_text(t["best"], 4), gains_text(t["best"]["gains"]), bound_text(c)])
    return rows


# ---------------------------------------------------------------------------------------------
# The conclusion


def significance(templates, d):
    return templates.fill("significant" if d[2] < 0 or d[1] > 0 else "not_significant")


def tied(first, values):
    """`first`, and the laws whose value equals its own: `a` (tied with `b`)."""
    ties = [f"`{law}`" for law in order(values) if law != first and values[law] == values[first]]
    return f"`{first}`" + (f" (tied with {', '.join(ties)})" if ties else "")


def decimals(values, least=2):
    """The decimals that print every two different values of `values` differently (at least
    `least`, at most 6): 0.436 and 0.444 are not both "0.44"."""
    values = [v for v in values if v is not None]
    for n in range(least, 7):
        printed = {}
        if all(printed.setdefault(f"{v:.{n}f}", v) == v for v in values):
            return n
    return 6


def window_claim(templates, s, w, mcs, stats, dstats, laws):
    """The fastest law of a window by median t_red, with its paired differences against every
    other law: median [interval], and the draws where it is faster and slower."""
    med = {law: stats[(s, law)][w][0] for law in laws}
    places = decimals(med.values())
    first = order(med)[0]
    against = []
    for other in order(med)[1:]:
        key = (s,) + ((first, other) if controller_order(first) < controller_order(other)
                      else (other, first))
        d = dstats[(*key, w)]
        faster = dstats[(*key, w, "faster")]
        slower = dstats[(*key, w, "slower")]
        n = dstats[(*key, w, "draws")]
        if key[1] != first:  # the stored difference is other − first: turn it round
            d = (-d[0], -d[2], -d[1])
            faster, slower = slower, faster
        against.append(templates.fill(
            "against", other=f"`{other}`", other_s=f"{med[other]:.{places}f}", diff=ci_text(d),
            significance=significance(templates, d), faster=str(faster), slower=str(slower),
            draws=str(n)))
    return templates.fill("window_claim", window=WINDOW_TEXT[w], best=tied(first, med),
                          best_s=f"{med[first]:.{places}f}", against="; ".join(against),
                          ranking=ranking(med))


def objective_claim(templates, s, stats, training_j, laws):
    mean = {law: stats[(s, law)]["objective_s.mean"][0] for law in laws}
    median = {law: stats[(s, law)]["objective_s.median"][0] for law in laws}
    w0 = {law: stats[(s, law)]["w0"][0] for law in laws}
    best = order(mean)[0]
    like = ranking(training_j) == ranking(mean)
    return templates.fill(
        "objective_claim", best=tied(best, mean),
        best_mean=ci_text(stats[(s, best)]["objective_s.mean"]),
        means=", ".join(f"`{law}` {mean[law]:.2f}" for law in order(mean)),
        ranking_mean=ranking(mean), ranking_median=ranking(median),
        same_as_w0=templates.fill("same_order" if ranking(mean) == ranking(w0)
                                  else "other_order", ranking_w0=ranking(w0)),
        ranking_train=ranking(training_j),
        holds=templates.fill("holds" if like else "does_not_hold"))


def caveats(templates, s, stats, scenario, objective, laws):
    """Tracking, chattering (on rig-harsh above all), failures and never of every law."""
    e_lim, c_lim = objective.e_lim, objective.c_lim
    tracking_parts = []
    for law in sorted(laws, key=controller_order):
        st = stats[(s, law)]
        tracking_parts.append(
            f"`{law}` {st['counts']['tracking']} of {st['draws']} draws above "
            f"{1000 * e_lim:g} mm (mean tracking term {st['tracking_s.mean'][0]:.2f} s)")
    rig = []
    for law in sorted(laws, key=controller_order):
        r = scenario[("rig-harsh", s, law)]
        c = r["chattering"]
        rig.append(f"`{law}` {number(c, 4)} N/s" + (
            f" ({c / c_lim:.1f} × the limit)" if c is not None and c > c_lim else ""))
    mc_chat = ", ".join(f"`{law}` {stats[(s, law)]['chattering'][0]:.0f}"
                        if stats[(s, law)]["chattering"] else f"`{law}` –"
                        for law in sorted(laws, key=controller_order))
    trouble = []
    for law in sorted(laws, key=controller_order):
        c = stats[(s, law)]["counts"]
        parts = []
        if c["failed"]:
            parts.append(f"failed on {c['failed']} draws")
        for w in WINDOWS:
            if c[f"never.{w}"]:
                parts.append(f"never below the threshold in {w} on {c[f'never.{w}']} draws")
        for name in ("harsh", "rig-harsh"):
            r = scenario[(name, s, law)]
            for w in WINDOWS:
                if r[f"{w}.failed"]:
                    why = (f" ({r['reason']} at t = {r['failure_time_s']:g} s)"
                           if r.get("reason") and r.get("failure_time_s") is not None else "")
                    parts.append(f"failed on `{name}`{why}")
                    break
                if r[f"{w}.never"]:
                    parts.append(f"never below the threshold on `{name}` in {w}")
        if parts:
            trouble.append(f"`{law}` " + ", ".join(parts))
    return templates.fill(
        "caveats", tracking="; ".join(tracking_parts), rig=", ".join(rig),
        c_lim=f"{c_lim:g}", mc_chattering=mc_chat,
        trouble="; ".join(trouble) if trouble else templates.fill("no_trouble"))


def baseline_claim(templates, s, stats, dstats, scenario, laws):
    """Where the baseline without swing feedback falls behind the feedback laws and where it does
    not: per window on the Monte-Carlo (w0 holds the ship motion from t = 0, w1 the impact), and
    on harsh and rig-harsh. It "falls behind" in a window when every feedback law is faster by a
    paired interval above 0."""
    if NO_SWING_FEEDBACK not in laws or len(laws) < 2:
        return ""
    b = NO_SWING_FEEDBACK
    feedback = [law for law in laws if law != b]
    parts = []
    for w in WINDOWS:
        med = {law: stats[(s, law)][w][0] for law in laws}
        behind = True
        for other in feedback:
            key = (s,) + ((b, other) if controller_order(b) < controller_order(other)
                          else (other, b))
            d = dstats[(*key, w)]
            lower = d[1] if key[1] == b else -d[2]  # the low end of b − other
            behind = behind and lower > 0
        fastest = order({k: med[k] for k in feedback})[0]
        parts.append(templates.fill(
            "baseline_window", window=WINDOW_TEXT[w], baseline_s=f"{med[b]:.2f}",
            rank=str(order(med).index(b) + 1), laws=str(len(laws)), best=f"`{fastest}`",
            best_s=f"{med[fastest]:.2f}",
            verdict=templates.fill("baseline_behind" if behind else "baseline_not_behind")))
    for name in ("harsh", "rig-harsh"):
        t = {law: scenario[(name, s, law)]["w1"] for law in laws}
        t0 = {law: scenario[(name, s, law)]["w0"] for law in laws}
        fastest = order({k: t[k] for k in feedback})[0]
        parts.append(f"`{name}`: {t0[b]:.2f} s from t = 0 and {t[b]:.2f} s after the impact "
                     f"(fastest feedback law after the impact `{fastest}` {t[fastest]:.2f} s)")
    return templates.fill("baseline", law=f"`{b}`", windows="; ".join(parts))


# ---------------------------------------------------------------------------------------------
# The report


def make_report(args):
    out = args.out_dir
    laws = [law for law in args.laws.split(",") if law]
    seeds = [s for s in args.seeds.split(",") if s]
    if not laws or not seeds:
        raise ReportError("--laws and --seeds must name at least one each")
    templates = Templates("fair_comparison.md.in")

    rounds = {(s, law): read_rounds(out, s, law, seeds) for s in STUDIES for law in laws}
    seed_runs = {key: {f"{i + 1}/{seed}": run for i, r in enumerate(v) for seed, run in r.items()}
                 for key, v in rounds.items()}  # every run of every round
    conv = {key: convergence(v, read_probes(out, *key)) for key, v in rounds.items()}
    tunes = {key: c["tune"] for key, c in conv.items()}
    objectives = {json.dumps(t["tune"]["objective"], sort_keys=True)
                  for v in seed_runs.values() for t in v.values()}
    budgets = {s: sorted({t["tune"]["budget_evaluations"] for (st, _), v in seed_runs.items()
                          if st == s for t in v.values()}) for s in STUDIES}
    training = sorted({", ".join(f"`{n}`" for n in t["training"]) for t in tunes.values()})
    if len(objectives) != 1 or len(training) != 1 or any(len(b) != 1 for b in budgets.values()):
        raise ReportError("the tunes do not share one objective, training set and budget per "
                          f"study: {sorted(objectives)}, {training}, {budgets}")
    objective = Objective(json.loads(objectives.pop()))
    # Each gain set as the binary resolves it (on harsh: `validate harsh --set /gains=FILE`).
    gain_files = {(s, law): os.path.abspath(os.path.join(args.gains_dir, f"{s}-{law}.json"))
                  for s in STUDIES for law in laws}
    for (s, law), path in gain_files.items():
        c = conv[(s, law)]
        best = read_json(os.path.join(c["folder"], "best-gains.json"))
        copied = read_json(path)
        if {k: v for k, v in copied.items() if k != "description"} != \
                {k: v for k, v in best.items() if k != "description"}:
            raise ReportError(f"{path}: not the gain set of the best seed ({c['best_seed']}) of "
                              f"study ({s}) of {law}")
    resolved = {g: resolve(args.cranebench, ["harsh"], [f"/gains={g}"])[0]["gains"]
                for g in list(gain_files.values()) + ["retuned"]}
    limits = sorted({g["force_limit_N"] for g in resolved.values()})
    if len(limits) != 1:
        raise ReportError(f"the gain sets do not share one force limit: {limits}")

    tune_wall = []
    for v in seed_runs.values():
        for r in v.values():
            timing_path = os.path.join(r["folder"], "timing.json")
            tune_wall.append(read_json(timing_path)["wall_time_s"]
                             if os.path.exists(timing_path) else None)
    training_j = {key: c["tune"]["best"]["objective_s"] for key, c in conv.items()}

    # harsh and rig-harsh: t_red per window, chattering, force, tracking, the objective
    runs = {"untuned": read_runs(os.path.join(out, "scenarios-untuned"))}
    for s in STUDIES:
        runs[s] = {}
        for law in laws:
            runs[s].update(read_runs(os.path.join(out, f"scenarios-{s}-{law}")))
    scenario_rows, scenario = [], {}
    for name in ("harsh", "rig-harsh"):
        records = [r for g in GAIN_SETS for (n, _), r in runs[g].items() if n == name]
        lengths = nominal_lengths(records, f"{out}: {name}")
        for g in GAIN_SETS:
            for law in laws:
                r = runs[g].get((name, law))
                if r is None:
                    raise ReportError(f"{out}: no run of {law} on {name} with the "
                                      f"{GAIN_SET_TEXT[g]} gains")
                entry = {"reason": r.get("reason"), "failure_time_s": r.get("failure_time_s"),
                         "chattering": chattering(r), "force": max_force(r),
                         "tracking": tracking(r), "score": objective.score([(r, lengths)])}
                cells = []
                for w in WINDOWS:
                    t, never, failed = window_t_red(r, w, lengths[w], objective.metric)
                    entry.update({w: t, f"{w}.never": never, f"{w}.failed": failed})
                    cells.append("failed" if failed else ("never" if never else f"{t:.2f}"))
                scenario[(name, g, law)] = entry
                e = entry["tracking"]
                scenario_rows.append([f"`{name}`", GAIN_SET_TEXT[g], f"`{law}`", *cells,
                                      number(entry["chattering"], 4), number(entry["force"], 3),
                                      "–" if e is None else f"{1000 * e:.1f}",
                                      terms_text(entry["score"])])

    mc_file = os.path.join(out, "mc-untuned")
    mcs = {"untuned": MonteCarlo.read([mc_file], "the untuned Monte-Carlo", objective)}
    for s in STUDIES:
        mcs[s] = MonteCarlo.read([os.path.join(out, f"mc-{s}-{law}") for law in laws],
                                 f"the study ({s}) Monte-Carlo", objective)
    for g, mc in mcs.items():
        missing = sorted(set(laws) - set(mc.draws))
        if missing:
            raise ReportError(f"{out}: the {GAIN_SET_TEXT[g]} Monte-Carlo has no runs of "
                              f"{', '.join(missing)}")
    if len({json.dumps(mc.axis_values, sort_keys=True) for mc in mcs.values()}) != 1:
        raise ReportError(f"{out}: the Monte-Carlo sweeps of the gain sets have different draws")
    stats = mc_stats(mcs, args.resamples, args.seed)
    diff_table, dstats = difference_rows(mcs, laws, args.resamples, args.seed)

    names, dumps, scale = figures(out, args.figures_dir, laws)
    map_cells = {g: {p["controller"]: [c["value"] for c in p["cells"] if c["state"] == "ok"]
                     for p in dumps[g]["panels"]} for g in GAIN_SETS}

    # Like with like: training J beside the held-out J; the rankings.
    like_rows, rank_rows, conclusions = [], [], []
    for s in STUDIES:
        train = {law: training_j[(s, law)] for law in laws}
        for law in sorted(laws, key=controller_order):
            st = stats[(s, law)]
            mean_terms = {t: st[f"{t}.mean"][0] for t in TERMS}
            mean_terms["objective_s"] = st["objective_s.mean"][0]
            like_rows.append([f"({s})", f"`{law}`", terms_text(conv[(s, law)]["tune"]["best"]),
                              terms_text(mean_terms), f"{st['objective_s.median'][0]:.3g}",
                              f"{scenario[('harsh', s, law)]['score']['objective_s']:.3g}",
                              f"{scenario[('rig-harsh', s, law)]['score']['objective_s']:.3g}"])
        by = {
            "training J": train,
            "Monte-Carlo J (mean)": {law: stats[(s, law)]["objective_s.mean"][0] for law in laws},
            "Monte-Carlo J (median)": {law: stats[(s, law)]["objective_s.median"][0]
                                       for law in laws},
            "Monte-Carlo t_red w0 (median)": {law: stats[(s, law)]["w0"][0] for law in laws},
            "Monte-Carlo t_red w1 (median)": {law: stats[(s, law)]["w1"][0] for law in laws},
            "`harsh` J": {law: scenario[("harsh", s, law)]["score"]["objective_s"]
                          for law in laws},
            "`rig-harsh` J": {law: scenario[("rig-harsh", s, law)]["score"]["objective_s"]
                              for law in laws},
            "`harsh` t_red w0 / w1": None, "`rig-harsh` t_red w0 / w1": None}
        for what, values in by.items():
            if values is None:
                name = what.split("`")[1]
                text = " ; ".join(
                    f"{w}: " + ranking({law: scenario[(name, s, law)][w] for law in laws})
                    for w in WINDOWS)
            else:
                text = ranking(values)
            rank_rows.append([f"({s})", what, text])
        not_converged = [f"`{law}`" for law in laws if not conv[(s, law)]["converged"]]
        on_bound = [f"`{law}` ({bound_text(conv[(s, law)])})" for law in laws
                    if conv[(s, law)]["open_bounds"]]
        conclusions.append(templates.fill(
            "conclusion", study=s, ties=ties_text(templates, train, conv, s, laws),
            within_spread=within_spread_text(templates, train, conv, s, laws),
            search=(templates.fill("search_not_converged", laws=", ".join(not_converged),
                                   round_gain=f"{100 * CONVERGED_ROUND:g}")
                    if not_converged else
                    templates.fill("search_converged", round_gain=f"{100 * CONVERGED_ROUND:g}")),
            bounds=templates.fill("bounds_none") if not on_bound else
            templates.fill("bounds_flagged", laws="; ".join(on_bound)),
            windows="\n".join("- " + window_claim(templates, s, w, mcs, stats, dstats, laws)
                              for w in WINDOWS),
            objective=objective_claim(templates, s, stats, train, laws),
            caveats=caveats(templates, s, stats, scenario, objective, laws),
            baseline=baseline_claim(templates, s, stats, dstats, scenario, laws)))

    first = next(iter(mcs["untuned"].axis_values.values()))
    map_text = "; ".join(
        f"{GAIN_SET_TEXT[g]}: " + ", ".join(
            f"`{law}` {min(map_cells[g][law]):.2f}–{max(map_cells[g][law]):.2f} s"
            for law in sorted(laws, key=controller_order) if map_cells[g].get(law))
        for g in GAIN_SETS)
    text = templates.fill(
        "document",
        smoke=templates.fill("smoke") if args.smoke else "",
        tunes=str(len(STUDIES) * len(laws)), seeds=", ".join(seeds), n_seeds=str(len(seeds)),
        searches=str(sum(len(v) for v in seed_runs.values())),
        laws=", ".join(f"`{law}`" for law in sorted(laws, key=controller_order)),
        n_laws=str(len(laws)),
        budget_a=str(budgets["a"][0]), budget_b=str(budgets["b"][0]),
        tune_time=minutes(None if None in tune_wall else sum(tune_wall)),
        held_out_time=minutes(args.held_out_wall_time_s), wall_time=minutes(args.wall_time_s),
        training=training[0], force_limit=f"{limits[0]:g}",
        chattering_limit=f"{objective.c_lim:g}", tracking_limit=f"{1000 * objective.e_lim:g}",
        w_c=f"{objective.w_c:g}", w_e=f"{objective.w_e:g}", w_f=f"{objective.w_f:g}",
        last_half=f"{100 * CONVERGED_LAST_HALF:g}", seed_spread=f"{100 * CONVERGED_SEED_SPREAD:g}",
        round_gain=f"{100 * CONVERGED_ROUND:g}", max_rounds=str(args.max_rounds),
        bound_u=f"{100 * BOUND_U:g}",
        draws=str(len(mcs["untuned"].axis_values)), axes=", ".join(
            f"`{k}`" for k in json.loads(first)),
        mc_windows=", ".join(f"{w} {mcs['untuned'].lengths[w]:g} s"
                             for w in mcs["untuned"].lengths),
        resamples=str(args.resamples), seed=str(args.seed),
        convergence_table=markdown_table(
            ["study", "law", "n", "global evals / population",
             "round 1: global stage's best J [s]", "round 1: J best per seed [s]",
             "round 1: seed spread", "round 1: best so far at 25/50/75/100 % [s]",
             "round 1: last-half gain", "best after each round [s]",
             "rounds 2, 3, ...: seeds whose global stage beat the best so far",
             "last round's gain",
             "evaluations (every round and seed)", "result: round / seed / evaluation",
             "verdict"],
            convergence_rows(conv, laws),
            ["l", "l", "r", "r", "r", "l", "r", "l", "r", "l", "l", "r", "r", "l", "l"]),
        tuned_table=markdown_table(
            ["study", "law", "J start [s]", "J best (swing + chattering + tracking + failures) [s]",
             "tuned gains", "on a bound"], tuned_rows(conv, laws),
            ["l", "l", "r", "r", "l", "l"]),
        scenario_table=markdown_table(
            ["scenario", "gains", "law", "t_red w0 [s]", "t_red w1 (impact) [s]",
             "chattering x+y [N/s]", "max \\|u\\| [N]", "tracking [mm]",
             "J (swing + chattering + tracking + failures) [s]"], scenario_rows,
            ["l", "l", "l", "r", "r", "r", "r", "r", "r"]),
        mc_table=markdown_table(
            ["gains", "law", "draws", "t_red w0 [s]", "never w0", "t_red w1 (impact) [s]",
             "never w1", "failed", "chattering x+y [N/s]", "max \\|u\\| [N]"],
            mc_rows(mcs, stats), ["l", "l", "r", "r", "r", "r", "r", "r", "r", "r"]),
        j_table=markdown_table(
            ["gains", "law", "J median [s]", "J mean [s]", "swing median / mean",
             "chattering median / mean", "tracking median / mean", "failures median / mean",
             "tracking error median [mm]",
             f"draws above {1000 * objective.e_lim:g} mm"],
            j_rows(mcs, stats, objective.e_lim), ["l", "l"] + ["r"] * 8),
        diff_table=markdown_table(
            ["difference", "w0 [s]", "lower / higher (w0)", "w1 [s]", "lower / higher (w1)",
             "J [s]", "lower / higher (J)"], diff_table),
        like_table=markdown_table(
            ["study", "law", "training J (terms) [s]", "held-out Monte-Carlo mean J (terms) [s]",
             "Monte-Carlo median J [s]", "`harsh` J [s]", "`rig-harsh` J [s]"], like_rows,
            ["l", "l", "r", "r", "r", "r", "r"]),
        rank_table=markdown_table(["study", "by", "laws, lowest first"], rank_rows,
                                  ["l", "l", "l"]),
        conclusions="\n\n".join(conclusions),
        pareto=names["pareto"], pareto_w1=names["pareto-w1"], map_untuned=names["map-untuned"], map_a=names["map-a"],
        map_b=names["map-b"], map_scale=f"{scale[0]:.2f}–{scale[1]:.2f} s", map_text=map_text)
    with open(args.out + ".tmp", "w", encoding="utf-8") as f:
        f.write(text + "\n")
    os.replace(args.out + ".tmp", args.out)


def main():
    p = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n\n")[0])
    p.add_argument("out_dir", metavar="OUT", help="the output folder of scripts/fair_comparison.sh")
    p.add_argument("--cranebench", required=True, help="the binary (resolves the gain sets)")
    p.add_argument("--out", required=True, help="the Markdown file to write")
    p.add_argument("--laws", default=",".join(LAWS), help="the laws compared, comma-separated")
    p.add_argument("--seeds", default="1,2,3",
                   help="the seeds of round 1 of every tune, comma-separated")
    p.add_argument("--max-rounds", type=int, default=4,
                   help="the script's FAIR_ROUNDS, the most rounds a search may take (for the text)")
    p.add_argument("--gains-dir", default=os.path.join("results", "fair"),
                   help="where the script copied each study's best gain set")
    p.add_argument("--smoke", action="store_true", help="label the report a smoke run")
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
