#!/usr/bin/python3
"""The README's integrator-study tables, from the CSV of cranebench_integrator_study.

    tools/integrator_study_table.py results/integrator_study.csv [--tolerance 0.005]

Prints (markdown):
  1. per law x gains, a row per key candidate: CPU s per 100 s run (median), steps and RHS
     evaluations per sample, max |d delta|, |d theta|, and the largest relative change of a swing
     metric against CVODE at rtol 1e-12 ("never" vs finite counts as a mismatch);
  2. the decision rule: for each CVODE candidate, the worst swing-metric change over the SMC and
     the Zhu-Khayati ASMC on both gain sets, its cost, and whether it is within --tolerance; the
     cheapest one within it is the CVODE default.
Every number comes from the CSV; nothing is typed in.
"""
import argparse
import csv
import math
import sys

KEY_CANDIDATES = [
    "adams rtol=1e-8",
    "adams rtol=1e-6",
    "adams rtol=1e-6 maxord=2",
    "adams rtol=1e-7 maxord=2",
    "adams-reinit rtol=1e-6 h0=1e-4 maxord=2",
    "bdf rtol=1e-6",
    "arkode-erk bs32 rtol=1e-6",
    "erk bs32 rtol=1e-6",
    "erk dp54 rtol=1e-6",
    "rk4 x1",
]
CVODE_FAMILIES = {"adams", "adams-reinit", "bdf"}
RULE_LAWS = {"ngo-hong-smc", "zhu-khayati-asmc"}


def read(paths):
    rows = []
    for path in paths:
        with open(path) as f:
            lines = [line for line in f if not line.startswith("#")]
        rows.extend(csv.DictReader(lines))
    return rows


def number(text):
    return float(text) if text not in ("", None) else math.nan


def change(row):
    value = number(row["max_rel_swing_change"])
    if math.isinf(value):
        return "mismatch"
    return f"{100 * value:.3f} %"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("csv", nargs="+")
    ap.add_argument("--tolerance", type=float, default=0.005)
    args = ap.parse_args()
    rows = [r for r in read(args.csv) if r["status"] == "ok"]
    if not rows:
        sys.exit("no ok rows")

    print("| law | gains | candidate | CPU s / 100 s | steps / sample | RHS / sample "
          "| max abs dδ, dθ [rad] | max swing-metric change |")
    print("|---|---|---|---:|---:|---:|---|---:|")
    for law in ["ngo-hong-smc", "zhu-khayati-asmc", "proposed-asmc"]:
        for gains in ["paper-saturated", "retuned"]:
            for name in KEY_CANDIDATES:
                match = [r for r in rows
                         if r["law"] == law and r["gains"] == gains and r["candidate"] == name]
                if not match:
                    continue
                r = match[0]
                print(f"| {law} | {gains} | {name} | {number(r['cpu_s_per_100s_median']):.3f} "
                      f"| {number(r['steps_per_sample']):.2f} | {number(r['rhs_per_sample']):.2f} "
                      f"| {number(r['max_abs_d_delta_rad']):.1e}, "
                      f"{number(r['max_abs_d_theta_rad']):.1e} | {change(r)} |")

    print()
    print(f"Decision rule (SMC and Zhu–Khayati ASMC, both gain sets, every swing metric within "
          f"{100 * args.tolerance:g} %), CVODE candidates by cost:")
    print()
    print("| CVODE candidate | worst change (SMC, ZK) | CPU s / 100 s (SMC; ZK; proposed, mean "
          "of both gain sets) | within |")
    print("|---|---:|---|---|")
    summary = []
    for name in sorted({r["candidate"] for r in rows if r["family"] in CVODE_FAMILIES}):
        mine = [r for r in rows if r["candidate"] == name]
        rule = [r for r in mine if r["law"] in RULE_LAWS]
        if len(rule) < 4:
            continue  # not run for every law and gain set
        worst = max(number(r["max_rel_swing_change"]) for r in rule)

        def mean_cpu(law):
            values = [number(r["cpu_s_per_100s_median"]) for r in mine if r["law"] == law]
            return sum(values) / len(values) if values else math.nan

        cost = (mean_cpu("ngo-hong-smc"), mean_cpu("zhu-khayati-asmc"), mean_cpu("proposed-asmc"))
        summary.append((sum(cost), name, worst, cost))
    for _, name, worst, cost in sorted(summary):
        within = "yes" if worst <= args.tolerance else "no"
        shown = "mismatch" if math.isinf(worst) else f"{100 * worst:.3f} %"
        print(f"| {name} | {shown} | {cost[0]:.3f}; {cost[1]:.3f}; {cost[2]:.3f} | {within} |")
    chosen = [s for s in sorted(summary) if s[2] <= args.tolerance]
    if chosen:
        print()
        print(f"Cheapest CVODE candidate within the rule: **{chosen[0][1]}**.")


if __name__ == "__main__":
    main()
