#!/usr/bin/env bash
# Test of the statistics and tables of tools/fair_comparison_report.py on synthetic Monte-Carlo
# runs whose medians, bootstrap intervals and paired differences are known by hand; also that
# unpaired draws are refused. Python only (no simulation): well under a second.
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
import sys

import numpy as np

import fair_comparison_report as fc
from reportlib import ReportError

failures = []


def check(condition, what):
    if not condition:
        failures.append(what)
        print(f"FAIL: {what}")


def run(point, law, w0, w1=1.0, status="ok", chat=(10.0, 5.0), force=(20.0, 30.0), values=None):
    """A sweep run record as cranebench_results.read_metrics gives it: windows [0, 30) and
    [30, 60); w0/w1 None is "never"."""
    return {"controller": law, "point": point, "point_name": f"p{point:04d}", "status": status,
            "axis_values": values if values is not None else {"m": 0.5 + point},
            "metrics": {"w0.start_s": 0.0, "w0.end_s": 30.0, "w1.start_s": 30.0, "w1.end_s": 60.0,
                        "w0.t_red_0.02rad_s": w0, "w1.t_red_0.02rad_s": w1,
                        "chattering_ux_N_per_s": chat[0], "chattering_uy_N_per_s": chat[1],
                        "max_abs_ux_N": force[0], "max_abs_uy_N": force[1]}}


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
try:
    fc.bootstrap_median([], 10, 1)
    check(False, "no values is refused")
except ReportError:
    pass

# window_t_red: never and failed count as the window's length.
check(fc.window_t_red(run(0, "x", 1.25), "w0") == (1.25, False, False), "t_red as measured")
check(fc.window_t_red(run(0, "x", None), "w0") == (30.0, True, False), "never = 30 s")
check(fc.window_t_red(run(0, "x", 1.0, status="failed"), "w1") == (30.0, False, True),
      "failed = the window's length")

# A paired Monte-Carlo of 5 draws: law B is 0.5 s slower than A on every draw but the last, where
# it never settles (30 s); law A fails on draw 2.
A, B = "proposed-asmc", "ngo-hong-smc"
t_a = [1.0, 2.0, 3.0, 4.0, 5.0]
records = [(run(p, A, t, status="failed" if p == 2 else "ok"), "a.json") for p, t in enumerate(t_a)]
records += [(run(p, B, t + 0.5 if p < 4 else None, chat=(100.0, 20.0), force=(50.0, 12.0)),
             "b.json") for p, t in enumerate(t_a)]
mc = fc.MonteCarlo(records, "synthetic")
check(mc.counts[A] == {"failed": 1, "never.w0": 0, "never.w1": 0}, f"A's counts {mc.counts[A]}")
check(mc.counts[B] == {"failed": 0, "never.w0": 1, "never.w1": 0}, f"B's counts {mc.counts[B]}")
# A's w0 values: 1, 2, 30 (failed), 4, 5 -> median 4; B's: 1.5, 2.5, 3.5, 4.5, 30 -> median 3.5.
rows, stats = fc.mc_rows({"untuned": mc}, 2000, 13)
check(stats[("untuned", A)]["w0"][0] == 4.0, f"A's median {stats[('untuned', A)]['w0']}")
check(stats[("untuned", B)]["w0"][0] == 3.5, f"B's median {stats[('untuned', B)]['w0']}")
check(stats[("untuned", B)]["chattering"] == (120.0, 120.0, 120.0), "B's chattering")
check(stats[("untuned", A)]["force_max"] == 30.0, "A's largest force, of its ok runs")
row_a = rows[0]
check(row_a[:3] == ["untuned (`retuned`)", f"`{A}`", 5] and row_a[4] == 0 and row_a[7] == 1
      and row_a[8] == "15 [15, 15]" and row_a[9] == "30.0",
      f"A's row {row_a}")
check(rows[1][1] == f"`{B}`" and rows[1][4] == 1, f"B's row, after A's {rows[1]}")
check(rows[0][3] == fc.ci_text(stats[("untuned", A)]["w0"]), "the table shows the statistic")
# Paired differences A - B per draw: -0.5, -0.5, 26.5, -0.5, -25 -> median -0.5; A faster on 4 of 5.
drows, dstats = fc.difference_rows({"untuned": mc}, 2000, 13)
d = dstats[("untuned", A, B, "w0")]
check(d[0] == -0.5 and d[1] <= -0.5 <= d[2], f"median paired difference -0.5 in its interval {d}")
check(dstats[("untuned", A, B, "w0", "faster")] == 0.8, "A faster on 80 % of the draws")
# After the impact only A's failed draw differs (30 - 1 = 29 s): median 0, and a resample's median
# is 29 when 3 or more of its 5 draws are that one (probability 5.8 % > 2.5 %): interval [0, 29].
check(dstats[("untuned", A, B, "w1")] == (0.0, 0.0, 29.0), "after the impact: 0 [0, 29]")
check(drows == [[f"untuned (`retuned`): `{A}` − `{B}`", fc.ci_text(d), "80 %",
                 "0.00 [0.00, 29.00]", "0 %"]], f"the difference table {drows}")
# The same resamples for every statistic: the interval of the differences is the bootstrap of
# the per-draw differences with the same seed.
check(d == fc.bootstrap_median(np.array([-0.5, -0.5, 26.5, -0.5, -25.0]), 2000, 13),
      "the paired interval resamples whole draws")

# Unpaired draws are refused: another draw at the same point, or a missing draw.
for bad, what in (
        (records[:-1] + [(run(4, B, 1.0, values={"m": 99.0}), "b.json")], "other axis values"),
        (records[:-1], "a missing draw"),
        (records + [records[0]], "a draw run twice")):
    try:
        fc.MonteCarlo(bad, "synthetic")
        check(False, f"{what} is refused")
    except ReportError as e:
        check("paired" in str(e) or "twice" in str(e), f"{what}: message {e}")

table = fc.markdown_table(["a", "b"], [["x", 1]])
check(table == "| a | b |\n|:---|---:|\n| x | 1 |", f"markdown table {table!r}")
check(fc.ranking({"x": 2.0, "y": 1.0, "z": 3.0}) == "`y` < `x` < `z`", "ranking")

if failures:
    print(f"{len(failures)} check(s) failed")
    sys.exit(1)
print("PASS: tools/fair_comparison_report.py statistics and tables")
PY
