#!/usr/bin/python3
"""Convergence of a `cranebench tune`: the best objective against the evaluations, from its log.

    /usr/bin/python3 tools/plot_tune.py TUNE_OUT_DIR [--out FILE] [--dpi 110]

Reads TUNE_OUT_DIR/tune-log.jsonl (the log `cranebench tune` appends one evaluation per line to;
harness/tune/tune_log.hpp describes it) and writes TUNE_OUT_DIR/convergence.png (or --out): the
objective of every evaluation (dots, coloured by stage: start, global, local) and the best so far
(a step line), on a log axis when the objectives span more than a decade; the stage boundaries as
vertical lines; the best evaluation marked. The path written is printed on stdout. A torn last line
(a crash while it was written) is left out, as `cranebench tune` leaves it out when it resumes.

Uses Debian's python3-matplotlib, hence /usr/bin/python3. Exit status: 0 figure written, 2 bad
input (no log, not a tune log, no evaluation in it).
"""
import argparse
import json
import math
import os
import sys

STAGE_COLOURS = {"start": "tab:green", "global": "tab:blue", "local": "tab:orange"}


def fail(message):
    sys.stderr.write(f"plot_tune.py: error: {message}\n")
    sys.exit(2)


def score(value):
    """A score of the log: a number, or "inf", "-inf", "nan" for a non-finite one."""
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise TypeError(value)
    if isinstance(value, str) and value not in ("inf", "-inf", "nan"):
        raise ValueError(value)
    return float(value)


def read_log(path):
    """(header, evaluations) of a tune log; complete lines only."""
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read()
    except OSError as e:
        fail(f"cannot read '{path}': {e.strerror}")
    lines = text.split("\n")[:-1]  # the part after the last newline is torn (or empty)
    if not lines:
        fail(f"'{path}' is empty: not a tune log")
    try:
        header = json.loads(lines[0])
        evaluations = [json.loads(line) for line in lines[1:]]
    except json.JSONDecodeError as e:
        fail(f"'{path}': not a tune log: {e}")
    if not isinstance(header, dict) or header.get("cranebench_tune_log") != 1:
        fail(f"'{path}': not a tune log (its first line has no \"cranebench_tune_log\": 1)")
    for i, e in enumerate(evaluations):
        if not isinstance(e, dict) or e.get("evaluation") != i + 1 or "objective_s" not in e:
            fail(f"'{path}': line {i + 2} is not evaluation {i + 1} of a tune log")
        for key in ("objective_s", "best_s"):
            try:
                e[key] = score(e.get(key))
            except (TypeError, ValueError):
                fail(f"'{path}': line {i + 2}: /{key}: expected a number (or \"inf\"), "
                     f"got {json.dumps(e.get(key))}")
    if not evaluations:
        fail(f"'{path}' holds no evaluation yet")
    return header, evaluations


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("tune_dir", help="the --out folder of a cranebench tune")
    parser.add_argument("--out", help="the figure (default TUNE_DIR/convergence.png)")
    parser.add_argument("--dpi", type=int, default=110)
    args = parser.parse_args()
    header, evaluations = read_log(os.path.join(args.tune_dir, "tune-log.jsonl"))
    out = args.out or os.path.join(args.tune_dir, "convergence.png")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = [e["evaluation"] for e in evaluations]
    # A non-finite objective (an overflowing penalty) is written as "inf" (or "nan"): not drawn.
    objective = [e["objective_s"] for e in evaluations]
    best = [e["best_s"] for e in evaluations]
    best_index = min(range(len(objective)),
                     key=lambda i: (math.isnan(objective[i]), objective[i], i))

    fig, ax = plt.subplots(figsize=(8, 4.5))
    for stage, colour in STAGE_COLOURS.items():
        drawn = [(x, y) for x, y, e in zip(n, objective, evaluations)
                 if e["stage"] == stage and math.isfinite(y)]
        xs = [x for x, _ in drawn]
        ys = [y for _, y in drawn]
        if xs:
            ax.scatter(xs, ys, s=10, color=colour, alpha=0.6, label=f"{stage} ({len(xs)})")
    ax.step(n, best, where="post", color="black", linewidth=1.5, label="best so far")
    ax.scatter([n[best_index]], [objective[best_index]], marker="*", s=160, color="crimson",
               zorder=5, label=f"best: {objective[best_index]:.4g} s (#{n[best_index]})")
    for i in range(1, len(evaluations)):
        if evaluations[i]["stage"] != evaluations[i - 1]["stage"]:
            ax.axvline(n[i] - 0.5, color="grey", linestyle=":", linewidth=1)
    positive = [y for y in objective if y > 0 and math.isfinite(y)]
    if positive and max(positive) / min(positive) > 10:
        ax.set_yscale("log")
    ax.set_xlabel("evaluation")
    ax.set_ylabel("objective J [s]")
    ax.set_xlim(0.5, max(header.get("budget_evaluations", n[-1]), n[-1]) + 0.5)
    ax.set_title(f"cranebench tune: {header.get('law', '?')}, "
                 f"{', '.join(header.get('parameters', []))}", fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="upper right")
    fig.tight_layout()
    try:
        fig.savefig(out, dpi=args.dpi)
    except OSError as e:
        fail(f"cannot write '{out}': {e.strerror}")
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
