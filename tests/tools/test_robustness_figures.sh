#!/usr/bin/env bash
# Test of tools/robustness_figures.py (robustness maps and Pareto figures):
#   1. synthetic sweep outputs written here (two bases, three grid axes, failed and "never" runs
#      in known places; a zipped sweep; the same sweep as metrics.csv only; an incomplete copy)
#      and synthetic run outputs for the Pareto figure: the cells, the colour scale, the points
#      and the fronts the tool dumps (--dump) are compared with values worked out by hand;
#   2. a tiny real sweep of the binary (gains x payload mass x rope length, 4 s: the paper gains
#      make the proposed ASMC fail at t = 0 and leave the SMC's swing above 0.02 rad) and a real
#      `cranebench run` folder: every drawn cell is the run's metric in metrics.csv, the failures
#      are marked;
#   3. determinism: two runs write the same PNG bytes, with no matplotlib version in them;
#   4. every bad input: exit 2 and the message.
#   test_robustness_figures.sh CRANEBENCH_BINARY SOURCE_DIR
# Builds nothing. Exit 0 pass, 1 fail, 77 skip (Debian's /usr/bin/python3 lacks matplotlib/h5py).
set -u

bin=${1:?usage: test_robustness_figures.sh CRANEBENCH_BINARY SOURCE_DIR}
src=${2:?usage: test_robustness_figures.sh CRANEBENCH_BINARY SOURCE_DIR}
py=/usr/bin/python3
tool="$src/tools/robustness_figures.py"

if ! "$py" -c 'import matplotlib, h5py, numpy' >/dev/null 2>&1; then
  echo "SKIP: $py cannot import matplotlib, h5py and numpy (apt-get install python3-matplotlib python3-h5py)"
  exit 77
fi
[[ -x "$bin" ]] || { echo "FAIL: no cranebench binary at $bin"; exit 1; }
[[ -f "$tool" ]] || { echo "FAIL: no $tool"; exit 1; }

tmp=$(mktemp -d "${TMPDIR:-/tmp}/cranebench_robustness.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
cd "$tmp" || exit 1
status=0
fail() { echo "FAIL: $*"; status=1; }

# runs NAME ARGS...: the tool, stdout/stderr in NAME.out/NAME.err, exit status in $rc.
runs() {
  local name=$1
  shift
  "$py" "$tool" "$@" >"$name.out" 2>"$name.err"
  rc=$?
}
expect_ok() {  # NAME ARGS...
  runs "$@"
  [[ $rc -eq 0 ]] || fail "$1: exit $rc: $(cat "$1.err")"
}

# ---------------------------------------------------------------------------------------------
# 1. Synthetic outputs
"$py" - <<'EOF' || fail "writing the synthetic outputs"
import csv, json, os

METRICS = ["w0.t_red_0.02rad_s", "w0.peak_swing_rad", "chattering_ux_N_per_s",
           "chattering_uy_N_per_s"]
LAWS = ["proposed-asmc", "ngo-hong-smc"]


def run(scenario, controller, status="ok", t_red=None, cx=1.0, cy=2.0, extra=None):
    failed = status != "ok"
    return {"scenario": scenario, "controller": controller, "gains": "g", "status": status,
            "reason": "swing angle beyond 1.45 rad (divergence)" if failed else None,
            "failure_time_s": 0.5 if failed else None, "samples": 1001,
            "solver": {"steps": 1000, "rhs_evaluations": 4000},
            "metrics": {"w0.t_red_0.02rad_s": None if failed else t_red,
                        "w0.peak_swing_rad": None if failed else 0.1,
                        "chattering_ux_N_per_s": None if failed else cx,
                        "chattering_uy_N_per_s": None if failed else cy},
            "timing": {"wall_time_s": 0.01}, **(extra or {})}


def write_sweep(folder, axes, points, runs, mode="grid", bases=("b1",), csv_only=False):
    os.makedirs(os.path.join(folder, "points"), exist_ok=True)
    plan = {"cranebench_sweep_format": 1, "cranebench_version": "0.1.0",
            "description": f"synthetic {os.path.basename(folder)}", "mode": mode, "seed": 1,
            "trace_every": 0, "set": [], "gains": "g",
            "bases": [{"ref": b, "name": b, "controllers": LAWS, "scenario_hash": "0",
                       "gains_hash": "0"} for b in bases],
            "axes": [{"name": n, "pointers": [f"/x/{n}"], "operation": "set", "values": v}
                     for n, v in axes],
            "points": points}
    with open(os.path.join(folder, "sweep.json"), "w") as f:
        json.dump(plan, f, indent=1)
    finished = sorted({r["point"] for r in runs})
    for p in finished:
        with open(os.path.join(folder, "points", f"p{p:04d}.json"), "w") as f:
            f.write("{}")
    doc = {"cranebench_version": "0.1.0", "runs": runs,
           "sweep": {"description": plan["description"], "shard": "0/1",
                     "points_expected": len(points), "points_finished": len(finished),
                     "complete": len(finished) == len(points)}}
    if not csv_only:
        with open(os.path.join(folder, "metrics.json"), "w") as f:
            json.dump(doc, f, indent=1)
        return
    with open(os.path.join(folder, "metrics.csv"), "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["scenario", "controller", "gains", "status", "reason", "failure_time_s",
                    "steps", "rhs_evaluations", *METRICS, "point", "point_name", "base",
                    *[n for n, _ in axes]])
        for r in runs:
            w.writerow([r["scenario"], r["controller"], r["gains"], r["status"], r["reason"] or "",
                        "" if r["failure_time_s"] is None else r["failure_time_s"], 1000, 4000,
                        *["" if r["metrics"][m] is None else repr(r["metrics"][m])
                          for m in METRICS],
                        r["point"], r["point_name"], r["base"],
                        *[json.dumps(r["axis_values"][n]) for n, _ in axes]])


# The grid: two bases (outermost), m x l x k; t_red = m + l + k/100 + (1 for base b2), except:
#   proposed-asmc at m = 2, l = 0.4: every run failed;
#   proposed-asmc at m = 1, l = 0.2: every run never;
#   proposed-asmc at m = 1, l = 0.4, b2, k = 20: failed (the cell: median of 1.5, 1.6, 2.5);
#   proposed-asmc at m = 2, l = 0.2, b1, k = 10: never (median of 2.4, 3.3, 3.4, never = 3.35).
axes = [("m", [1, 2]), ("l", [0.2, 0.4]), ("k", [10, 20])]
points, runs = [], []
for base in ("b1", "b2"):
    for m in (1, 2):
        for l in (0.2, 0.4):
            for k in (10, 20):
                i = len(points)
                name = f"p{i:04d}"
                points.append({"point": i, "name": name, "base": base, "values": [m, l, k]})
                extra = {"point": i, "point_name": name, "base": base,
                         "axis_values": {"m": m, "l": l, "k": k}}
                t = m + l + k / 100 + (1 if base == "b2" else 0)
                for law in ("proposed-asmc", "ngo-hong-smc"):
                    status, value = "ok", t
                    if law == "proposed-asmc":
                        if (m, l) == (2, 0.4) or ((m, l, base, k) == (1, 0.4, "b2", 20)):
                            status = "failed"
                        elif (m, l) == (1, 0.2) or ((m, l, base, k) == (2, 0.2, "b1", 10)):
                            value = None
                    runs.append(run(f"{base}.{name}", law, status, value, extra=extra))
write_sweep("grid", axes, points, runs, bases=("b1", "b2"))
write_sweep("grid-csv", axes, points, runs, bases=("b1", "b2"), csv_only=True)
# Incomplete: point p0001 (b1, m = 1, l = 0.2, k = 20) not finished.
write_sweep("grid-incomplete", axes, points, [r for r in runs if r["point"] != 1],
            bases=("b1", "b2"))

# A zipped sweep: a = 1, 2, 3 with b = 10, 20, 30; only the diagonal holds points.
zaxes = [("a", [1, 2, 3]), ("b", [10, 20, 30])]
zpoints, zruns = [], []
for i in range(3):
    name = f"p{i:04d}"
    zpoints.append({"point": i, "name": name, "base": "b1", "values": [i + 1, 10 * (i + 1)]})
    for law in LAWS:
        zruns.append(run(f"b1.{name}", law, "ok", 0.5 * (i + 1),
                         extra={"point": i, "point_name": name, "base": "b1",
                                "axis_values": {"a": i + 1, "b": 10 * (i + 1)}}))
write_sweep("zip", zaxes, zpoints, zruns, mode="zip")

# Two `cranebench run`-like outputs for the Pareto figure (x = ux + uy chattering).
#   tuned   proposed: (10, 2), (20, 1), (30, 1.5: dominated); smc: (100, 4), a failed run
#   untuned proposed: (5, 3), (40, never); smc: (50, 5)
# The proposed front: (5, 3), (10, 2), (20, 1); the smc front: (50, 5), (100, 4).
def batch(folder, rows):
    os.makedirs(folder, exist_ok=True)
    with open(os.path.join(folder, "metrics.json"), "w") as f:
        json.dump({"cranebench_version": "0.1.0", "runs": rows}, f, indent=1)


batch("tuned", [run("s1", "proposed-asmc", t_red=2.0, cx=4, cy=6),
                run("s2", "proposed-asmc", t_red=1.0, cx=15, cy=5),
                run("s3", "proposed-asmc", t_red=1.5, cx=20, cy=10),
                run("s1", "ngo-hong-smc", t_red=4.0, cx=60, cy=40),
                run("s2", "ngo-hong-smc", "failed")])
batch("untuned", [run("s1", "proposed-asmc", t_red=3.0, cx=2, cy=3),
                  run("s2", "proposed-asmc", t_red=None, cx=30, cy=10),
                  run("s1", "ngo-hong-smc", t_red=5.0, cx=25, cy=25)])
EOF

# The map over m x l: every other dimension (k, the two bases) aggregated by the median.
expect_ok map-grid map grid --x m --y l --out grid.png --dump grid.json
expect_ok map-csv map grid-csv --x m --y l --out grid-csv.png --dump grid-csv.json
expect_ok map-facet map grid --x m --y l --facet base --out facet.png --dump facet.json
expect_ok map-max map grid --x m --y l --aggregate max --out max.png --dump max.json
expect_ok map-log map grid --x m --y l --colour-scale log --out log.png --dump log.json
expect_ok map-zip map zip --out zip.png --dump zip.json
runs map-incomplete map grid-incomplete --x m --y l --out incomplete.png
[[ $rc -eq 2 ]] || fail "incomplete sweep: exit $rc, expected 2"
grep -qF "grid-incomplete: incomplete sweep: 1 of 16 points missing (p0001)" map-incomplete.err ||
  fail "incomplete sweep: message: $(cat map-incomplete.err)"
grep -qF -- "--allow-incomplete" map-incomplete.err || fail "incomplete sweep: no hint of the flag"
[[ ! -e incomplete.png ]] || fail "incomplete sweep: a figure was written anyway"
expect_ok map-allow map grid-incomplete --x m --y l --allow-incomplete --out incomplete.png \
  --dump incomplete.json
grep -qF "warning: grid-incomplete: incomplete sweep: 1 of 16 points missing" map-allow.err ||
  fail "--allow-incomplete: no warning: $(cat map-allow.err)"
expect_ok pareto pareto --input tuned=tuned --input untuned=untuned --out pareto.png \
  --dump pareto.json
# Two folders under one label are pooled (e.g. one run folder per law).
expect_ok pareto-pooled pareto --input all=tuned --input all=untuned --out pooled.png \
  --dump pooled.json
expect_ok pareto-input pareto --input tuned=tuned --input untuned=untuned --per input \
  --out pareto-input.png --dump pareto-input.json

"$py" - <<'EOF' || fail "the synthetic figures' data (above)"
import json, math

def load(name):
    with open(name) as f:
        return json.load(f)

def cell(doc, law, x, y, facet=None):
    for p in doc["panels"]:
        if p["controller"] == law and p["facet_value"] == facet:
            for c in p["cells"]:
                if c["x"] == x and c["y"] == y:
                    return c
    raise AssertionError(f"no cell {law} {x} {y} {facet}")

def same(a, b):
    return a is not None and b is not None and math.isclose(a, b, rel_tol=1e-12)

errors = []
def check(ok, what):
    if not ok:
        errors.append(what)

def check_cell(doc, law, x, y, state, value=None, runs=None, failed=0, never=0, missing=0,
               facet=None):
    c = cell(doc, law, x, y, facet)
    got = (c["state"], c["runs"], c["failed"], c["never"], c["missing"])
    want = (state, runs, failed, never, missing)
    check(got == want and (value is None and c["value"] is None or same(c["value"], value)),
          f"{law} at ({x}, {y}{', ' + str(facet) if facet else ''}): got {c}, expected {want} "
          f"value {value}")

g = load("grid.json")
check(g["x"] == {"name": "m", "values": [1, 2]}, f"x axis: {g['x']}")
check(g["y"] == {"name": "l", "values": [0.2, 0.4]}, f"y axis: {g['y']}")
check(g["aggregated_over"] == ["k"], f"aggregated over: {g['aggregated_over']}")
check("median over k (2 values) × the 2 bases" in g["cell"], f"cell text: {g['cell']}")
check([p["controller"] for p in g["panels"]] == ["proposed-asmc", "ngo-hong-smc"],
      "panels: " + str([p["controller"] for p in g["panels"]]))
P, S = "proposed-asmc", "ngo-hong-smc"
check_cell(g, P, 2, 0.4, "failed", runs=4, failed=4)
check_cell(g, P, 1, 0.2, "never", runs=4, never=4)
check_cell(g, P, 1, 0.4, "ok", 1.6, runs=4, failed=1)
check_cell(g, P, 2, 0.2, "ok", 3.35, runs=4, never=1)
check_cell(g, S, 1, 0.2, "ok", 1.85, runs=4)
check_cell(g, S, 2, 0.4, "ok", 3.05, runs=4)
check(same(g["colour_scale"]["vmin"], 1.6) and same(g["colour_scale"]["vmax"], 3.35),
      f"colour scale: {g['colour_scale']} (expected 1.6 .. 3.35, the lowest and highest cell)")

lg = load("log.json")
check(lg["colour_scale"] == {**g["colour_scale"], "kind": "log"}, f"log scale: {lg['colour_scale']}")

c = load("grid-csv.json")
check([p["cells"] for p in c["panels"]] == [p["cells"] for p in g["panels"]],
      "metrics.csv and metrics.json give different cells")

f = load("facet.json")
check(f["facet"] == {"name": "base", "values": ["b1", "b2"]}, f"facet: {f['facet']}")
check_cell(f, P, 1, 0.4, "ok", 1.55, runs=2, facet="b1")
check_cell(f, P, 1, 0.4, "ok", 2.5, runs=2, failed=1, facet="b2")
check_cell(f, P, 2, 0.2, "never", runs=2, never=1, facet="b1")  # median of 2.4 and never
check_cell(f, P, 2, 0.2, "ok", 3.35, runs=2, facet="b2")
check_cell(f, P, 2, 0.4, "failed", runs=2, failed=2, facet="b2")

m = load("max.json")
check_cell(m, P, 2, 0.2, "never", runs=4, never=1)   # the max with a never is never
check_cell(m, P, 1, 0.4, "ok", 2.5, runs=4, failed=1)
check_cell(m, S, 1, 0.2, "ok", 2.4, runs=4)

z = load("zip.json")
for law in (P, S):
    for i, a in enumerate([1, 2, 3]):
        for j, b in enumerate([10, 20, 30]):
            if i == j:
                check_cell(z, law, a, b, "ok", 0.5 * (i + 1), runs=1)
            else:
                check_cell(z, law, a, b, "absent", runs=0)

inc = load("incomplete.json")
check(inc["points_expected"] == 16 and inc["points_missing"] == 1,
      f"incomplete: {inc['points_expected']} expected, {inc['points_missing']} missing")
check_cell(inc, P, 1, 0.2, "never", runs=3, never=3, missing=1)
check_cell(inc, S, 1, 0.2, "ok", 2.3, runs=3, missing=1)  # median of 1.3, 2.3, 2.4

p = load("pareto.json")
check(p["x_metric"] == "chattering_ux+uy_N_per_s" and p["y_metric"] == "w0.t_red_0.02rad_s",
      f"pareto metrics: {p['x_metric']}, {p['y_metric']}")
check(p["fronts"] == {P: [[5.0, 3.0], [10.0, 2.0], [20.0, 1.0]], S: [[50.0, 5.0], [100.0, 4.0]]},
      f"pareto fronts: {p['fronts']}")
pts = {(q["label"], q["controller"], q["run"]): q for q in p["points"]}
check(len(pts) == 7, f"pareto: {len(pts)} points drawn, expected 7 (the failed run left out)")
check(pts[("tuned", P, "s3/proposed-asmc")]["on_front"] is False, "a dominated point on the front")
never = pts[("untuned", P, "s2/proposed-asmc")]
check(never["y"] is None and never["x"] == 40.0 and never["on_front"] is False,
      f"the never run: {never}")
check([i["failed"] for i in p["inputs"]] == [{P: 0, S: 1}, {P: 0, S: 0}],
      f"pareto failed counts: {[i['failed'] for i in p['inputs']]}")

o = load("pooled.json")
check([(i["label"], i["source"], i["runs"]) for i in o["inputs"]] == [("all", "tuned, untuned", 8)],
      f"pooled inputs: {o['inputs']}")
check(o["fronts"] == p["fronts"] and len(o["points"]) == 7,
      f"pooled: fronts {o['fronts']}, {len(o['points'])} points")

q = load("pareto-input.json")
med = {(r["label"], r["controller"]): (r["x"], r["y"]) for r in q["points"]}
check(med == {("tuned", P): (20.0, 1.5), ("tuned", S): (100.0, 4.0),
              ("untuned", P): (22.5, None), ("untuned", S): (50.0, 5.0)},
      f"pareto --per input medians: {med}")

if errors:
    print("\n".join(errors))
    raise SystemExit(1)
EOF

# The figures are PNGs, and their paths are printed.
for f in grid.png facet.png zip.png incomplete.png pareto.png pareto-input.png; do
  [[ "$(head -c 8 "$f" | od -An -tx1 | tr -d ' \n')" == "89504e470d0a1a0a" ]] || fail "$f is not a PNG"
done
grep -qxF grid.png map-grid.out || fail "map: the PNG's path not printed: $(cat map-grid.out)"

# Five laws, as the fair comparison draws them: a 2 x 2 grid with one base per law (each base
# runs its one law), t_red = m + l + k for the k-th law, and three labelled inputs of five laws
# for the Pareto figure (law k at (10 (k + 1) + label offset, k + 1 + label offset)).
"$py" - <<'EOF' || fail "the five-law figures"
import json, os, subprocess, sys

LAWS = ["proposed-asmc", "zhu-khayati-asmc", "ngo-hong-smc", "lqr", "shaped-pd"]
os.makedirs("five/points", exist_ok=True)
bases = [f"{law}-base" for law in LAWS]
points, runs = [], []
for b, law in zip(bases, LAWS):
    for m in (1, 2):
        for l in (0.2, 0.4):
            i = len(points)
            points.append({"point": i, "name": f"p{i:04d}", "base": b, "values": [m, l]})
            runs.append({"scenario": f"{b}.p{i:04d}", "controller": law, "gains": "g",
                         "status": "ok", "reason": None, "failure_time_s": None, "samples": 1,
                         "solver": {"steps": 1, "rhs_evaluations": 1},
                         "metrics": {"w0.t_red_0.02rad_s": m + l + LAWS.index(law),
                                     "w0.peak_swing_rad": 0.1, "chattering_ux_N_per_s": 1.0,
                                     "chattering_uy_N_per_s": 1.0},
                         "timing": {"wall_time_s": 0.01}, "point": i, "point_name": f"p{i:04d}",
                         "base": b, "axis_values": {"m": m, "l": l}})
            open(f"five/points/p{i:04d}.json", "w").write("{}")
plan = {"cranebench_sweep_format": 1, "cranebench_version": "0.1.0", "description": "five",
        "mode": "grid", "seed": 1, "trace_every": 0, "set": [], "gains": "g",
        "bases": [{"ref": b, "name": b, "controllers": [law], "scenario_hash": "0",
                   "gains_hash": "0"} for b, law in zip(bases, LAWS)],
        "axes": [{"name": "m", "pointers": ["/x/m"], "operation": "set", "values": [1, 2]},
                 {"name": "l", "pointers": ["/x/l"], "operation": "set", "values": [0.2, 0.4]}],
        "points": points}
json.dump(plan, open("five/sweep.json", "w"))
json.dump({"cranebench_version": "0.1.0", "runs": runs,
           "sweep": {"description": "five", "shard": "0/1", "points_expected": len(points),
                     "points_finished": len(points), "complete": True}},
          open("five/metrics.json", "w"))
for offset, label in enumerate(("untuned", "tuned-a", "tuned-b")):
    os.makedirs(f"five-{label}", exist_ok=True)
    rows = [{"scenario": "s1", "controller": law, "gains": "g", "status": "ok", "reason": None,
             "failure_time_s": None, "samples": 1, "solver": {"steps": 1, "rhs_evaluations": 1},
             "metrics": {"w0.t_red_0.02rad_s": k + 1 + offset, "w0.peak_swing_rad": 0.1,
                         "chattering_ux_N_per_s": 10.0 * (k + 1) + offset,
                         "chattering_uy_N_per_s": 0.0},
             "timing": {"wall_time_s": 0.01}} for k, law in enumerate(LAWS)]
    json.dump({"cranebench_version": "0.1.0", "runs": rows},
              open(f"five-{label}/metrics.json", "w"))

EOF
expect_ok map-five map five --x m --y l --out five.png --dump five.json
expect_ok pareto-five pareto --input untuned=five-untuned --input "tuned (a)=five-tuned-a" \
  --input "tuned (b)=five-tuned-b" --per input --out pareto-five.png --dump pareto-five.json
"$py" - <<'EOF' || fail "the five-law figures' data"
import json
LAWS = ["proposed-asmc", "zhu-khayati-asmc", "ngo-hong-smc", "lqr", "shaped-pd"]
errors = []
g = json.load(open("five.json"))
if [p["controller"] for p in g["panels"]] != LAWS:
    errors.append(f"five panels, in the laws' order: {[p['controller'] for p in g['panels']]}")
for k, p in enumerate(g["panels"]):
    for c in p["cells"]:
        if c["state"] != "ok" or abs(c["value"] - (c["x"] + c["y"] + k)) > 1e-12:
            errors.append(f"{p['controller']} cell {c}")
if (g["colour_scale"]["vmin"], g["colour_scale"]["vmax"]) != (1.2, 6.4):
    errors.append(f"one colour scale over the five panels: {g['colour_scale']}")
q = json.load(open("pareto-five.json"))
if sorted(q["fronts"]) != sorted(LAWS):
    errors.append(f"a front per law: {sorted(q['fronts'])}")
med = {(r["label"], r["controller"]): (r["x"], r["y"]) for r in q["points"]}
want = {(label, law): (10.0 * (k + 1) + o, k + 1.0 + o)
        for o, label in enumerate(("untuned", "tuned (a)", "tuned (b)"))
        for k, law in enumerate(LAWS)}
if med != want:
    errors.append(f"fifteen markers: {med}")
if errors:
    print("\n".join(errors))
    raise SystemExit(1)
EOF
for f in five.png pareto-five.png; do
  [[ "$(head -c 8 "$f" | od -An -tx1 | tr -d ' \n')" == "89504e470d0a1a0a" ]] || fail "$f is not a PNG"
done

# ---------------------------------------------------------------------------------------------
# 2. A tiny real sweep and a real run folder
cat >tiny.json <<'EOF'
{ "description": "tiny: gains x payload mass x rope length on c1-waves, 4 s",
  "base": "c1-waves", "set": ["/simulation/duration_s=4"],
  "controllers": ["proposed-asmc", "ngo-hong-smc"],
  "axes": [
    { "name": "gain_set", "pointer": "/gains", "values": ["retuned", "paper"] },
    { "name": "payload_mass_kg", "pointer": "/plant/payload_mass_kg", "values": [0.5, 2.0] },
    { "name": "rope_length_m", "pointer": "/plant/rope_length_m", "values": [0.2, 0.5] } ] }
EOF
"$bin" sweep tiny.json --jobs 2 -q --out real >real.log 2>&1
rc=$?
[[ $rc -eq 1 ]] || fail "cranebench sweep tiny.json exited $rc, expected 1 (failed runs): $(tail -3 real.log)"
"$bin" run c1-waves --gains retuned --trace-every 0 --set /simulation/duration_s=20 \
  --integrator erk --quiet --out run >run.log 2>&1 ||
  fail "cranebench run exited $?: $(tail -3 run.log)"
expect_ok real-map map real --x payload_mass_kg --y rope_length_m --facet gain_set \
  --out real.png --dump real.json
expect_ok real-pareto pareto --input sweep=real --input run=run --out real-pareto.png \
  --dump real-pareto.json
PYTHONPATH="$src/python" "$py" - <<'EOF' || fail "the real sweep's map (above)"
import json
from cranebench_results import read_metrics

doc = json.load(open("real.json"))
table = read_metrics("real/metrics.csv")
errors, cells = [], 0
for panel in doc["panels"]:
    for c in panel["cells"]:
        runs = [r for r in table if r["controller"] == panel["controller"]
                and r["axis_values"]["gain_set"] == panel["facet_value"]
                and r["axis_values"]["payload_mass_kg"] == c["x"]
                and r["axis_values"]["rope_length_m"] == c["y"]]
        if len(runs) != 1 or c["runs"] != 1:
            errors.append(f"{panel['controller']} {panel['facet_value']} {c}: {len(runs)} runs")
            continue
        r = runs[0]
        v = r["metrics"]["w0.t_red_0.02rad_s"]
        want = "failed" if r["status"] != "ok" else ("never" if v is None else "ok")
        if c["state"] != want or (want == "ok" and abs(c["value"] - v) > 1e-12):
            errors.append(f"{panel['controller']} {panel['facet_value']} ({c['x']}, {c['y']}): "
                          f"{c['state']} {c['value']}, metrics.csv: {r['status']} {v}")
        cells += 1
states = {(p["controller"], p["facet_value"]): {c["state"] for c in p["cells"]}
          for p in doc["panels"]}
# The paper gains make the proposed ASMC fail at t = 0, and the SMC's swing stay above 0.02 rad.
if states[("proposed-asmc", "paper")] != {"failed"}:
    errors.append(f"proposed-asmc with the paper gains: {states[('proposed-asmc', 'paper')]}")
if states[("ngo-hong-smc", "paper")] != {"never"}:
    errors.append(f"ngo-hong-smc with the paper gains: {states[('ngo-hong-smc', 'paper')]}")
if cells != 16:
    errors.append(f"{cells} cells checked, expected 16")
p = json.load(open("real-pareto.json"))
if {(i["label"], i["runs"]) for i in p["inputs"]} != {("sweep", 16), ("run", 3)}:
    errors.append(f"pareto inputs: {p['inputs']}")
if p["inputs"][0]["failed"]["proposed-asmc"] != 4:
    errors.append(f"pareto: the 4 failed proposed-asmc runs not counted: {p['inputs'][0]}")
if errors:
    print("\n".join(errors))
    raise SystemExit(1)
EOF

# ---------------------------------------------------------------------------------------------
# 3. Determinism: the same inputs give the same bytes; no matplotlib version in the file.
expect_ok again-map map real --x payload_mass_kg --y rope_length_m --facet gain_set --out real-2.png
expect_ok again-pareto pareto --input sweep=real --input run=run --out real-pareto-2.png
cmp -s real.png real-2.png || fail "map: two runs wrote different bytes"
cmp -s real-pareto.png real-pareto-2.png || fail "pareto: two runs wrote different bytes"
for f in real.png real-pareto.png; do
  ! grep -qa "matplotlib" "$f" || fail "$f names matplotlib (its version makes the bytes vary)"
done
# The footer names the source relative to the working directory.
grep -qF '"source": "real"' real.json || fail "map: the source is not the relative path 'real'"

# ---------------------------------------------------------------------------------------------
# 4. Bad input: exit 2 and the message.
expect_error() {  # MESSAGE ARGS...
  local message=$1
  shift
  runs error "$@"
  [[ $rc -eq 2 ]] || fail "$*: exit $rc, expected 2"
  grep -qF -- "$message" error.err || fail "$*: message lacks '$message': $(cat error.err)"
}
mkdir -p empty
expect_error "nowhere: no such folder" map nowhere
expect_error "empty: no sweep.json: not an output folder of \`cranebench sweep\`" map empty
expect_error "run: no sweep.json: not an output folder of \`cranebench sweep\` (it holds a metrics file" map run
echo '{"points": []}' >empty/sweep.json
expect_error "empty/sweep.json: no 'cranebench_sweep_format' member" map empty
expect_error "--x speed: grid/sweep.json has no axis 'speed'; axes: m, l, k, and 'base' (its 2 bases)" \
  map grid --x speed
expect_error "--facet kk: grid/sweep.json has no axis 'kk'" map grid --facet kk
expect_error "--metric w0.t_red_1rad_s: grid/metrics.json has no such metric; metrics: w0.t_red_0.02rad_s," \
  map grid --metric w0.t_red_1rad_s
expect_error "--x, --y and --facet must be different dimensions, got m, m" map grid --x m --y m
expect_error "--colour-scale log: the scale would start at 0 (--vmin); a log scale needs values > 0" \
  map grid --colour-scale log --vmin 0
expect_error "--controllers passive: grid/sweep.json has no controller passive; controllers: proposed-asmc, ngo-hong-smc" \
  map grid --controllers passive
expect_error "--input tuned: expected LABEL=DIR" pareto --input tuned --out x.png
expect_error "--input a=tuned/: tuned/ is given twice for the label 'a'" \
  pareto --input a=tuned --input a=tuned/ --out x.png
expect_error "nowhere: no such file" pareto --input a=nowhere --out x.png
expect_error "--chattering chatter: tuned/metrics.json has no such metric" \
  pareto --input a=tuned --chattering chatter --out x.png
# A Monte-Carlo sweep has random axes only: nothing to map (the shipped one, shortened to 1 s).
sed 's|"/simulation/duration_s=20"|"/simulation/duration_s=1"|' \
  "$src/scenarios/sweeps/mass-rope-monte-carlo.json" >mc.json
grep -q duration_s=1 mc.json || fail "cannot shorten the Monte-Carlo sweep: $(grep set mc.json)"
"$bin" sweep mc.json -q --jobs 2 --out mc >mc.log 2>&1 || fail "Monte-Carlo sweep: $(tail -3 mc.log)"
expect_error "mc/sweep.json: a map needs two grid dimensions (--x, --y); the sweep has 0 (random axes, which have no grid values: payload_mass_kg, rope_length_m)" \
  map mc
expect_error "--x payload_mass_kg: axis 'payload_mass_kg' of mc/sweep.json is random" \
  map mc --x payload_mass_kg --y rope_length_m

[[ $status -eq 0 ]] && echo "PASS: robustness_figures.py (synthetic and real sweeps, determinism, bad input)"
exit $status
