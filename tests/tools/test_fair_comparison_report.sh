#!/usr/bin/env bash
# Test of the statistics and tables of tools/fair_comparison_report.py on synthetic Monte-Carlo
# runs, tune logs and search points whose answers are known by hand: medians, bootstrap intervals,
# the nominal window lengths, the held-out objective J and its terms (the formula of
# harness/tune/objective.hpp), the draws above the tracking limit, the paired differences and
# the per-window shares of draws where the first law is faster, the bound flag, the convergence
# verdict, the generated claims; also that unpaired draws are refused. Python only (no
# simulation): well under a second.
#   test_fair_comparison_report.sh CRANEBENCH_BINARY SOURCE_DIR
# Exit 0 pass, 1 fail, 77 skip (Debian's /usr/bin/python3 lacks numpy or h5py).
set -u

src=${2:?usage: test_fair_comparison_report.sh CRANEBENCH_BINARY SOURCE_DIR}
py=/usr/bin/python3
if ! "$py" -c 'import numpy, h5py' >/dev/null 2>&1; then
  echo "SKIP: $py cannot import numpy and h5py (apt-get install python3-numpy python3-h5py)"
  exit 77
fi

PYTHONPATH="$src/tools" "$py" - <<'PY'
import json
import os
import sys
import tempfile

import numpy as np

import fair_comparison_report as fc
from reportlib import ReportError, Templates

failures = []


def check(condition, what):
    if not condition:
        failures.append(what)
        print(f"FAIL: {what}")


def close(a, b, tol=1e-12):
    return abs(a - b) <= tol * max(1.0, abs(b))


OBJECTIVE = fc.Objective({"threshold": "0.02rad", "chattering_limit_N_per_s": 500.0,
                          "chattering_weight_s": 100.0, "tracking_limit_m": 0.02,
                          "tracking_weight_s": 100.0, "failure_weight_s": 100.0})


def run(point, law, w0, w1=1.0, status="ok", chat=(10.0, 5.0), force=(20.0, 30.0), values=None,
        track=0.01):
    """A sweep run record as cranebench_results.read_metrics gives it: windows [0, 30) and
    [30, 60); w0/w1 None is "never". A failed run's windows end at its failure (2 s), as the
    binary writes them."""
    end = 60.0 if status == "ok" else 2.0
    return {"controller": law, "point": point, "point_name": f"p{point:04d}", "status": status,
            "axis_values": values if values is not None else {"m": 0.5 + point},
            "metrics": {"w0.start_s": 0.0, "w0.end_s": min(30.0, end), "w1.start_s": 30.0,
                        "w1.end_s": end,
                        "w0.t_red_0.02rad_s": w0, "w1.t_red_0.02rad_s": w1,
                        "chattering_ux_N_per_s": chat[0], "chattering_uy_N_per_s": chat[1],
                        "max_abs_ux_N": force[0], "max_abs_uy_N": force[1],
                        "rms_tracking_error_after_5s_m": track}}


# bootstrap_median: cases whose bootstrap distribution is known exactly.
# Two values {0, 1}: a resample's median is 0, 0.5 or 1 with probabilities 1/4, 1/2, 1/4, so with
# 2000 resamples the 2.5 % and 97.5 % percentiles are 0 and 1 (each end has ~500 resamples).
check(fc.bootstrap_median([0.0, 1.0], 2000, 13) == (0.5, 0.0, 1.0), "CI of {0, 1} is [0, 1]")
# Ten zeros and one 100: a resample's median is 100 only when 6 or more of its 11 draws are the
# 100 (probability 2e-4), so the interval is [0, 0] whatever the seed.
check(fc.bootstrap_median([0.0] * 10 + [100.0], 2000, 5) == (0.0, 0.0, 0.0),
      "one outlier in 11 leaves the interval at [0, 0]")
check(fc.bootstrap_median([2.5] * 7, 500, 1) == (2.5, 2.5, 2.5), "constant values: a point")
values = [3.0, 1.0, 4.0, 1.5, 5.0, 9.0, 2.0, 6.0, 5.5]
a, b = fc.bootstrap_median(values, 2000, 13), fc.bootstrap_median(values, 2000, 13)
check(a == b, f"the same seed gives the same interval: {a} vs {b}")
check(a[0] == 4.0 and a[1] <= 4.0 <= a[2] and 1.0 <= a[1] and a[2] <= 9.0,
      f"median 4 inside its interval inside the data: {a}")
check(fc.bootstrap_median(values, 2000, 14) != a, "another seed gives another interval")
# The mean: of {0, 1} resamples of two give 0, 0.5, 1 as for the median; of constants a point.
check(fc.bootstrap_mean([0.0, 1.0], 2000, 13) == (0.5, 0.0, 1.0), "mean CI of {0, 1}")
m = fc.bootstrap_mean(values, 2000, 13)
check(close(m[0], sum(values) / len(values)) and m[1] < m[0] < m[2], f"mean in its CI {m}")
try:
    fc.bootstrap_median([], 10, 1)
    check(False, "no values is refused")
except ReportError:
    pass

# nominal_lengths: start to the next start, the last window to the ok runs' end (a failed run's
# windows end at its failure, 2 s here, which must not shorten them).
ok, failed = run(0, "x", 1.0), run(1, "x", 1.0, status="failed")
check(fc.nominal_lengths([failed, ok], "t") == {"w0": 30.0, "w1": 30.0},
      "nominal windows 30 s and 30 s despite the failed run's 2 s")
for bad, what in (([failed], "no ok run"),
                  ([ok, {**ok, "metrics": {**ok["metrics"], "w1.end_s": 50.0}}], "other ends")):
    try:
        fc.nominal_lengths(bad, "t")
        check(False, f"{what} is refused")
    except ReportError:
        pass

# window_t_red: never and failed count as the window's nominal length.
check(fc.window_t_red(run(0, "x", 1.25), "w0", 30.0) == (1.25, False, False), "t_red as measured")
check(fc.window_t_red(run(0, "x", None), "w0", 30.0) == (30.0, True, False), "never = 30 s")
check(fc.window_t_red(run(0, "x", 1.0, status="failed"), "w1", 30.0) == (30.0, False, True),
      "failed = the window's length")

# The objective of one run (R = 1), by hand: the mean of the two windows' T, then the penalties.
L = {"w0": 30.0, "w1": 30.0}
s = OBJECTIVE.score([(run(0, "x", 1.0, 2.0), L)])
check(s == {"time_s": 1.5, "chattering_s": 0.0, "tracking_s": 0.0, "failure_s": 0.0,
            "objective_s": 1.5}, f"J of a clean run {s}")
# 750 N/s: 50 % over 500 -> 50 s; 0.03 m: 50 % over 0.02 -> 50 s; never in w1 -> 30 s.
s = OBJECTIVE.score([(run(0, "x", 1.0, None, chat=(600.0, 150.0), track=0.03), L)])
check(close(s["time_s"], 15.5) and close(s["chattering_s"], 50.0) and
      close(s["tracking_s"], 50.0) and close(s["objective_s"], 115.5), f"penalties {s}")
# A failed run: both windows at their length, w_F, its chattering and tracking not scored.
s = OBJECTIVE.score([(run(0, "x", 1.0, status="failed", chat=(1e4, 0.0), track=1.0), L)])
check(s == {"time_s": 30.0, "chattering_s": 0.0, "tracking_s": 0.0, "failure_s": 100.0,
            "objective_s": 130.0}, f"J of a failed run {s}")
# Two runs: the time term is the mean over all windows, a penalty averaged over the runs.
s = OBJECTIVE.score([(run(0, "x", 1.0, 3.0), L), (run(1, "x", 2.0, 2.0, track=0.04), L)])
check(close(s["time_s"], 2.0) and close(s["tracking_s"], 50.0), f"J of two runs {s}")
# A weight of 0 is no penalty; a null metric scores 0.
o0 = fc.Objective({**OBJECTIVE.settings, "chattering_weight_s": 0.0})
check(o0.score([(run(0, "x", 1.0, chat=(1e9, 0.0)), L)])["chattering_s"] == 0.0, "w_C = 0")
r = run(0, "x", 1.0)
r["metrics"]["rms_tracking_error_after_5s_m"] = None
check(OBJECTIVE.score([(r, L)])["tracking_s"] == 0.0, "a null tracking error scores 0")

# A paired Monte-Carlo of 5 draws: law B is 0.5 s slower than A on every draw but the last, where
# it never settles (30 s), and chatters at 750 N/s; law A fails on draw 2 and tracks 30 mm on
# draw 0.
A, B = "proposed-asmc", "ngo-hong-smc"
t_a = [1.0, 2.0, 3.0, 4.0, 5.0]
records = [(run(p, A, t, status="failed" if p == 2 else "ok", track=0.03 if p == 0 else 0.01),
            "a.json") for p, t in enumerate(t_a)]
records += [(run(p, B, t + 0.5 if p < 4 else None, chat=(600.0, 150.0), force=(50.0, 12.0)),
             "b.json") for p, t in enumerate(t_a)]
mc = fc.MonteCarlo(records, "synthetic", OBJECTIVE)
check(mc.lengths == {"w0": 30.0, "w1": 30.0}, f"the Monte-Carlo's windows {mc.lengths}")
check(mc.counts[A] == {"failed": 1, "tracking": 1, "never.w0": 0, "never.w1": 0},
      f"A's counts {mc.counts[A]}")
check(mc.counts[B] == {"failed": 0, "tracking": 0, "never.w0": 1, "never.w1": 0},
      f"B's counts {mc.counts[B]}")
# J per draw, by hand. A: (1+1)/2 + 50 tracking, 1.5, 30 + 100 failed, 2.5, 3.
# B: 1.25, 1.75, 2.25, 2.75, (30+1)/2, each + 50 chattering.
j_a = [51.0, 1.5, 130.0, 2.5, 3.0]
j_b = [51.25, 51.75, 52.25, 52.75, 65.5]
check(all(close(mc.values(A, "objective_s")[p], j_a[p]) for p in range(5)), "A's J per draw")
check(all(close(mc.values(B, "objective_s")[p], j_b[p]) for p in range(5)), "B's J per draw")
mcs = {"untuned": mc}
stats = fc.mc_stats(mcs, 2000, 13)
sa, sb = stats[("untuned", A)], stats[("untuned", B)]
# A's w0 values: 1, 2, 30 (failed), 4, 5 -> median 4; B's: 1.5, 2.5, 3.5, 4.5, 30 -> median 3.5.
check(sa["w0"][0] == 4.0, f"A's median {sa['w0']}")
check(sb["w0"][0] == 3.5, f"B's median {sb['w0']}")
check(close(sa["objective_s.median"][0], 3.0) and close(sa["objective_s.mean"][0], 37.6),
      f"A's J median 3, mean 37.6: {sa['objective_s.median']}, {sa['objective_s.mean']}")
check(close(sb["objective_s.median"][0], 52.25) and close(sb["objective_s.mean"][0], 54.7),
      f"B's J median 52.25, mean 54.7")
check(close(sa["tracking_s.mean"][0], 10.0) and sa["tracking_s.median"][0] == 0.0,
      "A's tracking term: mean 10 s (one draw of five at 50 s), median 0")
check(close(sa["failure_s.mean"][0], 20.0) and close(sb["chattering_s.mean"][0], 50.0),
      "A's failure term mean 20 s, B's chattering term 50 s")
check(sb["chattering"] == (750.0, 750.0, 750.0), "B's chattering")
check(sa["force_max"] == 30.0, "A's largest force, of its ok runs")
check(close(sa["tracking_median"], 0.01), "A's median tracking error (ok runs) 10 mm")
rows = fc.mc_rows(mcs, stats)
row_a = rows[0]
check(row_a[:3] == ["untuned (`retuned`)", f"`{A}`", 5] and row_a[4] == 0 and row_a[7] == 1
      and row_a[8] == "15 [15, 15]" and row_a[9] == "30.0", f"A's row {row_a}")
check(rows[1][1] == f"`{B}`" and rows[1][4] == 1, f"B's row, after A's {rows[1]}")
check(rows[0][3] == fc.ci_text(sa["w0"]), "the table shows the statistic")
jrows = fc.j_rows(mcs, stats, 0.02)
check(jrows[0][2] == fc.ci_text(sa["objective_s.median"]) and jrows[0][-1] == "1 / 5"
      and jrows[0][-2] == "10.0", f"A's J row {jrows[0]}")
# A's swing term per draw: 1, 1.5, 30 (failed), 2.5, 3 -> median 2.5, mean 7.6.
check(jrows[0][4:8] == ["2.5 / 7.6", "0 / 0", "0 / 10", "0 / 20"], f"A's terms {jrows[0][4:8]}")

# Paired differences A - B per draw: -0.5, -0.5, 26.5, -0.5, -25 -> median -0.5; A faster on 4
# of 5, slower on 1.
drows, dstats = fc.difference_rows(mcs, [A, B], 2000, 13)
d = dstats[("untuned", A, B, "w0")]
check(d[0] == -0.5 and d[1] <= -0.5 <= d[2], f"median paired difference -0.5 in its interval {d}")
check(dstats[("untuned", A, B, "w0", "faster")] == 4 and
      dstats[("untuned", A, B, "w0", "slower")] == 1, "w0: A faster on 4, slower on 1 of 5")
# After the impact only A's failed draw differs (30 - 1 = 29 s): median 0, and a resample's median
# is 29 when 3 or more of its 5 draws are that one (probability 5.8 % > 2.5 %): interval [0, 29].
check(dstats[("untuned", A, B, "w1")] == (0.0, 0.0, 29.0), "after the impact: 0 [0, 29]")
check(dstats[("untuned", A, B, "w1", "faster")] == 0 and
      dstats[("untuned", A, B, "w1", "slower")] == 1, "w1: A faster on 0, slower on 1 (4 tie)")
# J: A - B = -0.25, -50.25, 77.75, -50.25, -62.5: lower on 4, higher on 1, median -50.25.
dj = dstats[("untuned", A, B, "objective_s")]
check(close(dj[0], -50.25) and dstats[("untuned", A, B, "objective_s", "faster")] == 4,
      f"J difference {dj}")
check(drows == [[f"untuned (`retuned`): `{A}` − `{B}`", fc.ci_text(d), "4 / 1",
                 "0.00 [0.00, 29.00]", "0 / 1", fc.ci_text(dj), "4 / 1"]],
      f"the difference table {drows}")
# The same resamples for every statistic: the interval of the differences is the bootstrap of
# the per-draw differences with the same seed.
check(d == fc.bootstrap_median(np.array([-0.5, -0.5, 26.5, -0.5, -25.0]), 2000, 13),
      "the paired interval resamples whole draws")
# Five laws: every pair once, in the laws' order.
pairs = fc.law_pairs(list(fc.LAWS))
check(len(pairs) == 10 and pairs[0] == ("proposed-asmc", "zhu-khayati-asmc"), f"pairs {pairs}")

# Unpaired draws are refused: another draw at the same point, or a missing draw.
for bad, what in (
        (records[:-1] + [(run(4, B, 1.0, values={"m": 99.0}), "b.json")], "other axis values"),
        (records[:-1], "a missing draw"),
        (records + [records[0]], "a draw run twice")):
    try:
        fc.MonteCarlo(bad, "synthetic", OBJECTIVE)
        check(False, f"{what} is refused")
    except ReportError as e:
        check("paired" in str(e) or "twice" in str(e), f"{what}: message {e}")

# The bound flag: within 1 % of either end of the unit cube, on the search's own scale.
params = [{"name": "beta_N", "min": 0.1, "max": 50.0, "scale": "log"},
          {"name": "kappa/1", "min": 0.0, "max": 20.0, "scale": "linear"},
          {"name": "alpha", "min": 0.1, "max": 100.0, "scale": "log"},
          {"name": "k_star_initial_N", "min": 0.0, "max": 20.0, "scale": "linear"}]
hits = fc.bounds_hit(params, [0.995, 0.0, 0.5, 0.0101])
check(hits == [("beta_N", "max", 50.0, 0.995), ("kappa/1", "min", 0.0, 0.0)], f"hits {hits}")
check(fc.bounds_hit(params, [0.99, 0.01, 0.5, 0.5])[0][1] == "max" and
      len(fc.bounds_hit(params, [0.99, 0.01, 0.5, 0.5])) == 2, "exactly 1 % counts")
check(fc.physical_reason("kappa/1", "min", 0.0) is not None, "kappa >= 0 is physical")
check(fc.physical_reason("beta_N", "max", 50.0) is None, "beta's 50 N is not physical")
check(fc.physical_reason("k_star_initial_N", "min", 0.1) is None, "K*(0) >= 0.1 is a choice")
check(fc.physical_reason("k_smc_N/1", "max", 4000.0) is not None and
      fc.physical_reason("k_smc_N/1", "max", 10.0) is None, "K_smc: physical only beyond the limit")
check(fc.physical_reason("q_integral_per_m2s2/0", "min", 1e-6) is not None and
      fc.physical_reason("q_position_per_m2/0", "min", 1.0) is None, "the LQR's weights")
check(fc.u_value("0x1.0000000000000p-1") == 0.5, "a hex-float coordinate")


# The convergence verdict from synthetic tunes: best so far per evaluation in the logs.
def seed_run(bests, budget, best_at, u=("0x1.0p-1",), stopped="budget"):
    log = [{"evaluation": i + 1, "best_s": b} for i, b in enumerate(bests)]
    tune = {"best": {"objective_s": bests[-1], "evaluation": best_at, "u": list(u)},
            "budget_evaluations": budget, "evaluations": len(bests), "stopped_by": stopped,
            "parameters": [{"name": "alpha", "min": 0.1, "max": 100.0, "scale": "log"}]}
    return {"tune": tune, "log": log}


flat = [5.0, 2.0, 1.004, 1.003, 1.002, 1.001, 1.0, 1.0]
c = fc.search_stats({"1": seed_run(flat, 8, 7), "2": seed_run(flat[:-1] + [1.015], 8, 8)})
check(c["best_seed"] == "1" and c["so_far"] == {0.25: 2.0, 0.5: 1.003, 0.75: 1.001, 1.0: 1.0},
      f"best so far at 25/50/75/100 % {c['so_far']}")
check(close(c["last_half"], 0.003) and close(c["spread"], 0.015) and c["converged"],
      f"converged: 0.3 % over the last half, seeds 1.5 % apart {c['reasons']}")
c = fc.search_stats({"1": seed_run([5.0, 4.0, 3.0, 2.0, 1.5, 1.2, 1.01, 1.0], 8, 8),
                    "2": seed_run(flat, 8, 7)})
check(not c["converged"] and len(c["reasons"]) == 1 and "100.00 %" in c["reasons"][0],
      f"not converged: the best halved over the last half {c['reasons']}")
c = fc.search_stats({"1": seed_run(flat, 8, 7), "2": seed_run(flat[:-1] + [1.03], 8, 8)})
check(not c["converged"] and "3.00 %" in c["reasons"][0], f"seeds 3 % apart {c['reasons']}")
c = fc.search_stats({"1": seed_run(flat[:-1] + [1.0], 8, 7), "2": seed_run(flat, 8, 7)})
check(c["best_seed"] == "1", "a tie goes to the first seed")
c = fc.search_stats({"7": seed_run(flat[:5], 8, 5, stopped="converged")})
check(c["so_far"][0.75] == 1.002 and c["so_far"][1.0] == 1.002 and not c["converged"]
      and "one seed" in c["reasons"][0], f"an early stop keeps its last best; one seed {c}")
# The global stage's best against the start point.
r1 = seed_run(flat, 8, 7)
r1["tune"]["start"] = {"objective_s": 5.0}
for i, line in enumerate(r1["log"]):
    line["stage"] = "start" if i == 0 else ("global" if i < 5 else "local")
    line["objective_s"] = [5.0, 6.0, 1.004, 7.0, 8.0, 1.0, 1.0, 1.0][i]
c = fc.search_stats({"1": r1})
check(c["global_best"] == 1.004 and c["global_beat_start"] and c["global_beats"] == 1,
      f"the global stage explored {c}")
for line in r1["log"][1:5]:
    line["objective_s"] = 9.0
c = fc.search_stats({"1": r1})
check(c["global_best"] == 9.0 and not c["global_beat_start"] and c["global_beats"] == 0,
      "a global stage that never beat its start")
c = fc.search_stats({"1": seed_run(flat, 8, 7, u=("0x1.fep-1",))})
check(c["hits"] and c["hits"][0][:2] == ("alpha", "max"), f"the best point's bound {c['hits']}")

# The rounds: round 1 from the start point, each later one the whole search again from the best
# so far; converged when the last round moved the best by less than 0.5 % and its seeds agree.
r_1 = {"1": seed_run([3.0, 2.0, 1.5, 1.2], 4, 4), "2": seed_run([3.0, 2.5, 2.0, 1.6], 4, 4)}
r_2 = {"1001": seed_run([1.2, 1.1, 1.0, 1.0], 4, 3), "1002": seed_run([1.2, 1.2, 1.2, 1.2], 4, 1)}
r_3 = {"2001": seed_run([1.0, 1.0, 0.998, 0.998], 4, 3),
       "2002": seed_run([1.0, 1.0, 1.0, 1.0], 4, 1)}
c = fc.convergence([r_1])
check(not c["converged"] and "one round" in c["reasons"][0], f"one round is not enough {c}")
c = fc.convergence([r_1, r_2])
check(not c["converged"] and "20.00 %" in c["reasons"][0] and c["best_round"] == 2
      and c["best_seed"] == "1001" and c["incumbents"] == [1.2, 1.0],
      f"a round that still moved the best by 20 % {c['reasons']}")
check(any("spread by 20.00 %" in r for r in c["reasons"]), f"its seeds 20 % apart {c['reasons']}")
c = fc.convergence([r_1, r_2, r_3])
check(c["converged"] and c["best_round"] == 3 and close(c["round_gain"], 0.002 / 0.998)
      and c["total_evaluations"] == 24 and c["first"]["spread"] > 0.3,
      f"converged: the last round moved the best by 0.2 % {c['reasons']}")
r_same = {"2001": seed_run([1.0] * 4, 4, 1), "2002": seed_run([1.0] * 4, 4, 1)}
c = fc.convergence([r_1, r_2, r_same])
check(c["converged"] and c["best_round"] == 2, "a tie keeps the earlier round's result")
# The bound probes: a bound is immaterial when no point past it beats the result by 0.5 %.
on_max = {"1": seed_run([2.0, 1.0], 2, 2, u=("0x1.fep-1",)),
          "2": seed_run([2.0, 1.0], 2, 2, u=("0x1.fep-1",))}
on_max["1"]["tune"]["best"]["gains"] = {"alpha": 100.0}
c = fc.convergence([on_max, on_max])
check(c["open_bounds"] == ["alpha"] and "not probed" in fc.bound_text(c), "an unprobed bound")
c = fc.convergence([on_max, on_max], {("alpha", "max"): [(200.0, 1.004), (1000.0, 1.2)]})
check(c["open_bounds"] == [] and "immaterial" in fc.bound_text(c)
      and "+0.40 %" in fc.bound_text(c), f"an immaterial bound: {fc.bound_text(c)}")
c = fc.convergence([on_max, on_max], {("alpha", "max"): [(200.0, 0.994), (1000.0, 1.2)]})
c = fc.convergence([on_max, on_max], {("alpha", "max"): []})
check(c["open_bounds"] == [] and "the gain set refuses every probe" in fc.bound_text(c),
      f"every probe refused: a limit of the law {fc.bound_text(c)}")
c = fc.convergence([on_max, on_max], {("alpha", "max"): [(200.0, 0.994), (1000.0, 1.2)]})
check(c["open_bounds"] == ["alpha"] and "**binding**" in fc.bound_text(c)
      and "-0.60 %" in fc.bound_text(c), f"a binding bound: {fc.bound_text(c)}")

# The generated claims: the fastest law of a window and its paired shares against the others.
templates = Templates("fair_comparison.md.in")
C = "zhu-khayati-asmc"
three = [(run(p, law, 1.0 + k + 0.1 * p), "x.json") for k, law in enumerate((C, A, B))
         for p in range(4)]
mc3 = {"a": fc.MonteCarlo(three, "three", OBJECTIVE)}
st3 = fc.mc_stats(mc3, 200, 13)
_, ds3 = fc.difference_rows(mc3, [A, B, C], 200, 13)
text = fc.window_claim(templates, "a", "w0", mc3, st3, ds3, [A, B, C])
check(f"`{C}` has the shortest median" in text and "faster on\n4 and slower on 0 of 4" in text
      and f"`{A}` (2.15 s) the paired difference is -1.00 [-1.00, -1.00]" in text,
      f"the w0 claim: {text}")
check(f"Order: `{C}` < `{A}` < `{B}`" in text, "the w0 order")
check(fc.tied("x", {"x": 1.0, "y": 1.0, "z": 2.0}) == "`x` (tied with `y`)" and
      fc.tied("z", {"x": 1.0, "z": 0.5}) == "`z`", "a tie at the top is said")

# Training J within 0.1 % of each other is a tie the conclusion names, with or without the same
# t_red on every training window (to the millisecond).
def best_of(*t_red):
    return {"tune": {"best": {"runs": [{"t_red_s": list(t)} for t in t_red]}}}


tie_conv = {("a", "x"): best_of((1.5590001,), (1.602,)), ("a", "y"): best_of((1.559,), (1.602,)),
            ("a", "z"): best_of((0.6,), (0.7,))}
tie = fc.ties_text(templates, {"x": 1.5112, "y": 1.5114, "z": 0.61}, tie_conv, "a", ["x", "y", "z"])
check("`x`, `y` tie: J 1.5112–1.5114 s, within 0.1 %" in tie and "to the millisecond" in tie
      and "`z`" not in tie, f"a tie with the same t_red: {tie!r}")
tie_conv[("a", "y")] = best_of((1.560,), (1.602,))
tie = fc.ties_text(templates, {"x": 1.5112, "y": 1.5114, "z": 0.61}, tie_conv, "a", ["x", "y", "z"])
check("`x`, `y` tie" in tie and "millisecond" not in tie, f"a tie, other t_red: {tie!r}")
check(fc.ties_text(templates, {"x": 1.5112, "y": 1.52, "z": 0.61}, tie_conv, "a",
                   ["x", "y", "z"]) == "", "0.6 % apart is no tie")

# Medians that print alike at 2 decimals but differ get the decimals that tell them apart.
check(fc.decimals([0.436, 0.444, 3.3]) == 3 and fc.decimals([0.44, 0.44, 0.47]) == 2
      and fc.decimals([0.4449, 0.4441]) == 3 and fc.decimals([1.5, 1.54, None]) == 2,
      "decimals")

# Training J closer together than a law's round-1 seed spread: a group the conclusion names (a
# pair is close when its J differ by less than the larger spread of the two; groups chain).
def spread_of(spread):
    return {"first": {"spread": spread}}


sp_conv = {("b", "p"): spread_of(0.15), ("b", "q"): spread_of(0.0), ("b", "r"): spread_of(0.01),
           ("b", "s"): spread_of(0.0)}
train_b = {"p": 0.6038, "q": 0.5908, "r": 0.6080, "s": 2.6}
text = fc.within_spread_text(templates, train_b, sp_conv, "b", ["p", "q", "r", "s"])
check("`q` 0.5908, `p` 0.6038, `r` 0.6080 s lie closer together" in text
      and "up to 15.00 % for `p`" in text and "`s`" not in text, f"a group by spread: {text!r}")
sp_conv[("b", "p")] = spread_of(0.02)  # 2.2 % apart from q: no longer close; r is 0.7 % from p
text = fc.within_spread_text(templates, train_b, sp_conv, "b", ["p", "q", "r", "s"])
check("`p` 0.6038, `r` 0.6080 s lie" in text and "`q`" not in text
      and "up to 2.00 % for `p`" in text, f"the spread bounds the group: {text!r}")
sp_conv[("b", "p")] = spread_of(0.0)
sp_conv[("b", "r")] = spread_of(0.005)  # p and r are 0.7 % apart: more than either spread
check(fc.within_spread_text(templates, train_b, sp_conv, "b", ["p", "q", "r", "s"]) == "",
      "J further apart than every spread: no group")

check(fc.ci_text((-0.002, -0.004, -0.001)) == "-0.002 [-0.004, -0.001]" and
      fc.ci_text((0.0, -0.004, 0.001)) == "0.00 [-0.00, 0.00]" and
      fc.ci_text((-1.07, -1.08, -1.06)) == "-1.07 [-1.08, -1.06]",
      "an interval below 0.005 that excludes 0 gets a third decimal")

table = fc.markdown_table(["a", "b"], [["x", 1]])
check(table == "| a | b |\n|:---|---:|\n| x | 1 |", f"markdown table {table!r}")
check(fc.ranking({"x": 2.0, "y": 1.0, "z": 3.0}) == "`y` < `x` < `z`", "ranking")
check(fc.ranking({"x": 1.0, "y": 1.0, "z": 0.5}) == "`z` < `x` = `y`", "a tie is =")
check(fc.gains_text({"lqr": {"q_angle_per_rad2": [10.0, 2.5]}, "alpha": 3.0}) ==
      "`alpha` 3, `q_angle_per_rad2` (10, 2.5)", "a loaded law's gains flattened")

with tempfile.TemporaryDirectory() as tmp:
    os.makedirs(os.path.join(tmp, "probes", "p1"))
    with open(os.path.join(tmp, "probes", "p1", "tune.json"), "w") as f:
        json.dump({"start": {"objective_s": 1.25}}, f)
    with open(os.path.join(tmp, "probes-a-x.txt"), "w") as f:
        f.write("out/elsewhere/probes/p1 alpha max 200.0\n"
                "out/elsewhere/probes/p2 beta/1 min -1.0 refused\n")
    check(fc.read_probes(tmp, "a", "x") == {("alpha", "max"): [(200.0, 1.25)],
                                            ("beta/1", "min"): []} and
          fc.read_probes(tmp, "b", "x") == {}, "the probes read back, a refused one without J")

# tools/fair_rounds.py: the rounds' seeds and folders, the incumbent, the stop rule, the probes.
import fair_rounds as fr

check(fc.round_seed(1, "2") == "2" and fc.round_seed(3, "2") == "2002" and
      fc.round_folder("o", "a", "x", 3, "2") == os.path.join("o", "tune-a-x-r3-seed2002") and
      fc.round_folder("o", "a", "x", 1, "2") == os.path.join("o", "tune-a-x-seed2"),
      "the seeds and folders of rounds 1 and 3")
with tempfile.TemporaryDirectory() as tmp:
    def fake(rnd, seed, j, u="0x1.8p-1", value=3.0):
        folder = fr.round_folder(tmp, "a", "x", rnd, seed)
        os.makedirs(folder)
        param = [{"name": "alpha", "min": 0.1, "max": 10.0, "scale": "log"},
                 {"name": "beta/0", "min": 1.0, "max": 2.0, "scale": "linear"},
                 {"name": "beta/1", "min": 1.0, "max": 2.0, "scale": "linear"}]
        with open(os.path.join(folder, "tune.json"), "w") as f:
            json.dump({"best": {"objective_s": j, "u": [u, "0x1p-1", "0x1p-1"],
                                "gains": {"alpha": value, "beta": [1.5, 1.5]}},
                       "parameters": param}, f)
        with open(os.path.join(folder, "best-gains.json"), "w") as f:
            json.dump({"description": f"{rnd}/{seed}", "alpha": value, "beta": [1.5, 1.5]}, f)
    fake(1, "1", 2.0)
    fake(1, "2", 1.5)
    check(fr.pick(tmp, "a", "x", 1, ["1", "2"]) == "continue", "round 1 always continues")
    fake(2, "1", 1.2)
    fake(2, "2", 1.3)
    check(fr.pick(tmp, "a", "x", 2, ["1", "2"]) == "continue" and
          json.load(open(fr.incumbent_file(tmp, "a", "x", 2)))["description"] == "2/1",
          "round 2 moved the best by 25 %: continue, its seed 1001 the incumbent")
    fake(3, "1", 1.197, u="0x1.fep-1", value=10.0)
    fake(3, "2", 1.25)
    check(fr.pick(tmp, "a", "x", 3, ["1", "2"]) == "stop", "a round gaining 0.25 % stops them")
    shipped = os.path.join(tmp, "shipped.json")
    with open(shipped, "w") as f:
        json.dump({"keys": {"alpha": {"min": 0.1, "max": 10.0, "scale": "log"},
                            "beta": {"min": 1, "max": 2}}}, f)
    lines = fr.probes(tmp, "a", "x", 3, shipped, ["1", "2"])
    values = [float(line.split()[4]) for line in lines]
    check(len(lines) == fr.PROBE_POINTS and close(values[0], 10.0 * 10 ** 0.125) and
          close(values[-1], 100.0) and all(line.split()[2:4] == ["alpha", "max"] for line in lines),
          f"8 probes up to a decade past the max {values}")
    probe = json.load(open(lines[-1].split()[0]))
    gains = json.load(open(os.path.join(os.path.dirname(lines[-1].split()[0]), probe["gains"])))
    check(probe["keys"] == {"beta": None, "alpha": {"min": 0.1, "max": 100.0, "scale": "log"}}
          and probe["budget"] == {"evaluations": 1} and close(gains["alpha"], 100.0)
          and gains["beta"] == [1.5, 1.5], f"a probe: the start point alone, its bound widened {probe}")
    # A best point near a physical end (K*(0) >= its floor 0) is not probed past it.
    for rnd, seed in ((4, "1"), (4, "2")):
        folder = fr.round_folder(tmp, "a", "x", rnd, seed)
        os.makedirs(folder)
        with open(os.path.join(folder, "tune.json"), "w") as f:
            json.dump({"best": {"objective_s": 1.0, "u": ["0x1p-8"],
                                "gains": {"k_star_initial_N": 0.08}},
                       "parameters": [{"name": "k_star_initial_N", "min": 0.0, "max": 20.0,
                                       "scale": "linear"}]}, f)
        with open(os.path.join(folder, "best-gains.json"), "w") as f:
            json.dump({"k_star_initial_N": 0.08}, f)
    check(fr.probes(tmp, "a", "x", 4, shipped, ["1", "2"]) == [],
          "no probe past a physical end, though the best point is not exactly on it")
    check(fr.probe_values({"min": 0.0, "max": 200.0, "scale": "linear"}, "max")[-1] == 400.0 and
          close(fr.probe_values({"min": 0.1, "max": 1.0, "scale": "log"}, "min")[-1], 0.01),
          "probes on a linear max and a log min")

if failures:
    print(f"{len(failures)} check(s) failed")
    sys.exit(1)
print("PASS: tools/fair_comparison_report.py statistics and tables")
PY
