#!/usr/bin/python3
"""Compare two cranebench metrics files run by run (the integrator convergence study).

For every (scenario, controller) present in both files and every metric, the relative difference
|a - b| / max(|b|, floor) is computed (floor 1e-9 keeps exact zeros comparable); a metric that is
null in one file and a number in the other counts as a mismatch. Prints, per run, the worst metric
and its relative difference, and the fraction of metrics within --tol (default 1 %).

    /usr/bin/python3 tools/compare_metrics.py CANDIDATE.json REFERENCE.json [--tol 0.01]
The files are read through python/cranebench_results (metrics.json or metrics.csv, of a run or a
sweep, or a folder holding one), hence Debian's /usr/bin/python3 (python3-numpy, python3-h5py).
Exit status: 0 when every metric of every run is within --tol, 1 otherwise, 2 when a file cannot
be read.
"""
import argparse
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir, "python"))
from cranebench_results import ResultsError, read_metrics  # noqa: E402


def load(path):
    return read_metrics(path).by_key()


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("candidate")
    ap.add_argument("reference")
    ap.add_argument("--tol", type=float, default=0.01)
    ap.add_argument("--skip", default="max_k_N",
                    help="comma-separated metric names to leave out (default: max_k_N, which is "
                         "e^|sigma| at t = 0 and identical by construction)")
    args = ap.parse_args()
    skip = set(filter(None, args.skip.split(",")))
    try:
        a, b = load(args.candidate), load(args.reference)
    except ResultsError as e:
        print(f"compare_metrics.py: {e}", file=sys.stderr)
        return 2
    all_ok = True
    print(f"{'scenario':18} {'controller':18} {'within':>8} {'worst metric':34} {'rel.diff':>10}")
    for key in b:
        if key not in a:
            continue
        ma, mb = a[key]["metrics"], b[key]["metrics"]
        total, ok, worst, worst_name = 0, 0, 0.0, ""
        for name, vb in mb.items():
            if name in skip or name.endswith(".start_s") or name.endswith(".end_s"):
                continue
            va = ma.get(name)
            total += 1
            if va is None and vb is None:
                ok += 1
                continue
            if va is None or vb is None:
                rel = float("inf")
            else:
                rel = abs(va - vb) / max(abs(vb), 1e-9)
            if rel <= args.tol:
                ok += 1
            if rel > worst:
                worst, worst_name = rel, name
        all_ok &= ok == total
        worst_text = "null vs value" if worst == float("inf") else f"{worst:.2e}"
        print(f"{key[0]:18} {key[1]:18} {ok:>3}/{total:<4} {worst_name:34} {worst_text:>10}")
    return 0 if all_ok else 1


if __name__ == "__main__":
    sys.exit(main())
