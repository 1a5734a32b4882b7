#!/usr/bin/python3
"""Writes results/REPORT.md from cranebench outputs (never from separate simulations).

    /usr/bin/python3 tools/make_report.py --cranebench build/cli/cranebench --out results/REPORT.md \
        --metrics paper=out/paper/metrics.json --metrics paper-saturated=... --metrics retuned=... \
        --analysis paper=out/analysis-paper.json --analysis retuned=out/analysis-retuned.json \
        [--rig results/RIG_EFFECTS.md] [--set /pointer=value ...]

scripts/reproduce.sh runs everything that feeds it. Every number in the report comes from those
files: the metrics (read through python/cranebench_results), the `cranebench analyze --json`
outputs, and the scenarios and gain sets of the runs as the binary resolves them (`cranebench
validate SCENARIO... --set /gains=GAINS [--set ...] --print-resolved`, with the --set arguments the
runs were made with; a key they leave out takes the schema's default, tools/reportlib.py). The statements about the paper's claims are computed from the metrics
(claims()); the paper's own figures are reportlib.PAPER_SUPPRESSION_S. The fixed text is
tools/templates/report.md.in.
"""
import argparse
import json
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir, "python"))
from cranebench_results import ResultsError, read_metrics  # noqa: E402

import reportlib  # noqa: E402
from reportlib import PAPER_SUPPRESSION_S, ReportError  # noqa: E402

CONTROLLERS = ["proposed-asmc", "zhu-khayati-asmc", "ngo-hong-smc"]
# The industrial baselines shipped with cranebench as law libraries (laws/): extra rows of the run
# tables, marked, and in no claim of the paper's.
BASELINES = ["lqr", "shaped-pd"]
SCENARIOS = ["c1-waves", "c2-uncertainty", "c3-initial-swing", "c4-impact", "harsh"]
ADAPTIVE = {"proposed-asmc", "zhu-khayati-asmc"}
SHORT = {"proposed-asmc": "the proposed ASMC", "zhu-khayati-asmc": "the Zhu–Khayati ASMC",
         "ngo-hong-smc": "the SMC"}
SCENARIO = reportlib.Defaults("scenario")
GAINS = reportlib.Defaults("gain-set")
TEMPLATES = reportlib.Templates("report.md.in")
PAPER = {"paper_proposed_s": f"{PAPER_SUPPRESSION_S['proposed-asmc']:g}",
         "paper_smc_s": f"{PAPER_SUPPRESSION_S['ngo-hong-smc']:g}"}


def fmt(v, spec=".2f", never="never"):
    if v is None:
        return never
    if isinstance(v, float) and not math.isfinite(v):
        return never
    if abs(v) >= 1e5 or (abs(v) < 1e-3 and v != 0):
        return f"{v:.2e}"
    return format(v, spec)


def number(v):
    """A value of a resolved document as written: 0.125, 2, −0.45 (a true minus sign)."""
    return f"{v:g}".replace("-", "−")


def tolerance(v):
    return f"{v:g}".replace("e-0", "e-")


def count(n, noun):
    word = {1: "one", 2: "two", 3: "three", 4: "four", 5: "five"}.get(n, str(n))
    return f"{word} {noun}{'' if n == 1 else 's'}"


def names(items):
    items = list(items)
    return ", ".join(items[:-1]) + " and " + items[-1] if len(items) > 1 else "".join(items)


def seconds(v):
    return "never" if v is None else f"{fmt(v)} s"


# ---------------------------------------------------------------------------------------------
# Inputs


class Inputs:
    """The metrics per gain set ({(scenario, controller): record}), the analyses per gain set and
    the resolved scenarios and gain sets (per gain set: {scenario: doc}, gains doc)."""

    def __init__(self, cranebench, metrics, analyses, sets=()):
        self.runs, self.version = {}, "?"
        for name, path in metrics:
            table = read_metrics(path)
            self.runs[name] = table.by_key()
            self.version = table.version or self.version
        self.analyses = {}
        for name, path in analyses:
            try:
                with open(path, encoding="utf-8") as f:
                    self.analyses[name] = json.load(f)
            except (OSError, ValueError) as e:
                raise ReportError(f"{path}: {e}") from None
        self.scenario_names = [s for s in SCENARIOS
                               if any(s == sc for runs in self.runs.values() for sc, _ in runs)]
        self.scenarios, self.gains = {}, {}
        for gains in self.runs:
            docs = reportlib.resolve(cranebench, self.scenario_names,
                                     [f"/gains={gains}", *sets])
            self.scenarios[gains] = {d["name"]: d["scenario"] for d in docs}
            self.gains[gains] = docs[0]["gains"]

    def scenario(self, name, pointer, gains=None):
        gains = gains or next(iter(self.scenarios))
        return SCENARIO.get(self.scenarios[gains][name], pointer)

    def present(self, name, pointer, gains=None):
        """The value the resolved scenario sets at `pointer`, or None (no default)."""
        node = self.scenarios[gains or next(iter(self.scenarios))][name]
        for token in [t for t in pointer.split("/") if t]:
            node = node.get(token) if isinstance(node, dict) else None
        return node

    def gain(self, gains, pointer):
        return GAINS.get(self.gains[gains], pointer)

    def common(self, pointer):
        """The value of a scenario key that every scenario of the matrix shares (else an error:
        the text states one value)."""
        values = {json.dumps(self.scenario(s, pointer)) for s in self.scenario_names}
        if len(values) != 1:
            raise ReportError(f"the scenarios differ in {pointer} ({', '.join(sorted(values))}); "
                              "the report states one value")
        return self.scenario(self.scenario_names[0], pointer)

    def common_gain(self, pointer):
        values = {json.dumps(self.gain(g, pointer)) for g in self.gains}
        if len(values) != 1:
            raise ReportError(f"the gain sets differ in {pointer} ({', '.join(sorted(values))}); "
                              "the report states one value")
        return self.gain(next(iter(self.gains)), pointer)

    def first_scenario(self, test):
        """The first scenario of the matrix for which test(name) holds, or None."""
        return next((s for s in self.scenario_names if test(s)), None)


def integrator_text(doc_get, short):
    method = doc_get("/simulation/integrator/method")
    name = {"adams": "CVODE Adams", "bdf": "CVODE BDF"}.get(method, f"`{method}`")
    rtol = tolerance(doc_get("/simulation/integrator/relative_tolerance"))
    if short:
        return f"{name} rtol {rtol}"
    text = f"{name}, rtol {rtol}, atol {tolerance(doc_get('/simulation/integrator/absolute_tolerance'))}"
    if method in ("adams", "bdf"):
        order = doc_get("/simulation/integrator/max_order")
        text += f", max order {order}" if order else ", CVODE's own order selection"
    return text


# ---------------------------------------------------------------------------------------------
# Tables


def run_table(runs):
    lines = [TEMPLATES.fill("results_header")]
    for sc in SCENARIOS:
        for c in CONTROLLERS + BASELINES:
            r = runs.get((sc, c))
            if r is None:
                continue
            m = r["metrics"]
            if c in BASELINES:
                c = f"{c} (baseline, not in the paper)"
            if r["status"] != "ok":
                lines.append(f"| {sc} | {c} | **failed** at t = {fmt(r['failure_time_s'], '.3f')} s:"
                             f" {r['reason']} |" + " — |" * 13)
                continue
            impact = "—"
            if "w1.start_s" in m:
                impact = f"{fmt(m.get('w1.t_red_0.02rad_s'))} / {fmt(m.get('w1.peak_swing_rad'), '.3f')}"
            umax = max(m["max_abs_ux_N"], m["max_abs_uy_N"])
            chat = m["chattering_ux_N_per_s"] + m["chattering_uy_N_per_s"]
            lines.append(
                f"| {sc} | {c} | ok | {fmt(m.get('w0.t_red_0.02rad_s'))} | "
                f"{fmt(m.get('w0.t_red_0.05rad_s'))} | {fmt(m.get('w0.t_red_10pct_s'))} | "
                f"{fmt(m.get('w0.peak_swing_rad'), '.3f')} | "
                f"{fmt(m.get('w0.decay_time_constant_s'), '.1f', 'n/a')} | {impact} | "
                f"{fmt(m.get('rms_tracking_error_after_5s_m'), '.4f')} | "
                f"{fmt(m.get('max_tracking_error_m'), '.3f')} | {fmt(umax, '.1f')} | "
                f"{fmt(m['rms_ux_N'], '.2f')}, {fmt(m['rms_uy_N'], '.2f')} | {fmt(chat, '.0f')} | "
                f"{fmt(m.get('final_k_star_N'), '.2f', '—')} | {fmt(m.get('max_k_N'), '.3g', '—')} |")
    return "\n".join(lines)


def analysis_table(doc):
    lines = [TEMPLATES.fill("analysis_header")]
    for ch in doc["channels"]:
        poles = ", ".join(
            f"{p['re']:.4g}{'+' if p['im'] >= 0 else '−'}{abs(p['im']):.4g}i" if p["im"] != 0
            else f"{p['re']:.4g}" for p in ch["poles"])
        coeffs = ", ".join(f"{c:.5g}" for c in ch["coefficients"])
        lines.append(
            f"| {ch['channel']} | {ch['rope_length_m']} | {ch['lambda1']:.5g} | {ch['lambda2']:.5g} | "
            f"{ch['lambda3']:.5g} | {coeffs} | {poles} | "
            f"{fmt(ch.get('natural_frequency_radps'), '.4f', '—')} | "
            f"{fmt(ch.get('damping_ratio'), '.4f', '—')} | "
            f"{fmt(ch.get('slowest_time_constant_s'), '.2f')} | {'yes' if ch['hurwitz'] else 'no'} |")
    return "\n".join(lines)


# ---------------------------------------------------------------------------------------------
# Statements computed from the metrics


def claims(inputs):
    """Computed statements about the paper's headline (harsh conditions, Fig. 5)."""
    out = []
    for gains, runs in inputs.runs.items():
        t = {}
        for c in CONTROLLERS:
            r = runs.get(("harsh", c))
            if r is None:
                continue
            t[c] = (r["status"], r["metrics"].get("w0.t_red_0.02rad_s"),
                    r["metrics"].get("w0.t_red_0.05rad_s"))
        parts = []
        for c, (status, t02, t05) in t.items():
            if status != "ok":
                parts.append(f"{c} failed")
            else:
                parts.append(f"{c} {seconds(t02)} (0.05 rad: {seconds(t05)})")
        verdict = []
        p, s = t.get("proposed-asmc"), t.get("ngo-hong-smc")
        if p and s and p[0] == "ok" and s[0] == "ok" and p[1] is not None and s[1] is not None:
            verdict.append(TEMPLATES.fill("verdict_order", faster="faster" if p[1] < s[1]
                                          else "not faster", proposed=fmt(p[1]), smc=fmt(s[1]),
                                          **PAPER))
            z = t.get("zhu-khayati-asmc")
            if z and z[0] == "ok" and z[1] is not None:
                between = min(p[1], s[1]) <= z[1] <= max(p[1], s[1])
                verdict.append(TEMPLATES.fill("verdict_between", zk=fmt(z[1]),
                                              between="between" if between else "not between"))
        elif p and p[0] != "ok":
            verdict.append(TEMPLATES.fill("verdict_no_run"))
        else:
            verdict.append(TEMPLATES.fill("verdict_no_comparison"))
        out.append(TEMPLATES.fill("claim", gains=gains, runs="; ".join(parts),
                                  verdicts="; ".join(verdict)))
    return "\n".join(out)


def reached(runs, scenario="harsh", key="w0.t_red_0.02rad_s"):
    """{controller: t_red or None} for the runs that finished ok."""
    out = {}
    for c in CONTROLLERS:
        r = runs.get((scenario, c))
        if r is not None and r["status"] == "ok":
            out[c] = r["metrics"].get(key)
    return out


def limits_text(inputs, gains):
    limit = inputs.gain(gains, "/force_limit_N") if "force_limit_N" in inputs.gains[gains] else None
    floor = inputs.gains[gains].get("k_star_min_N")
    return ", ".join([f"{limit:g} N force limit" if limit is not None else "no force limit",
                      f"K* ≥ {floor:g}" if floor is not None else "K* unbounded"])


def meaning_literal(inputs, gains, runs):
    failed = [c for c in CONTROLLERS if runs.get(("harsh", c), {}).get("status") == "failed"]
    smc = runs.get(("harsh", "ngo-hong-smc"))
    # The first sample: the failed adaptive run with the largest K (its only sample is t = 0, so
    # its tracking error is e(0) and its max K is K(0)).
    first = [r for r in runs.values() if r["controller"] in ADAPTIVE and r["status"] == "failed"
             and r["samples"] == 1 and r["metrics"].get("max_k_N") is not None]
    first_sample = ""
    if first:
        r = max(first, key=lambda r: (r["metrics"]["max_k_N"], -SCENARIOS.index(r["scenario"])))
        lambda12 = inputs.gain(gains, "/lambda1")[1]
        error = r["metrics"]["max_tracking_error_m"]
        first_sample = TEMPLATES.fill("meaning_first_sample", error=f"{error:.3g}",
                                      sigma=f"{lambda12 * error:.0f}", scenario=r["scenario"],
                                      k=f"{r['metrics']['max_k_N']:.1e}")
    return TEMPLATES.fill(
        "meaning_literal", gains=gains, limits=limits_text(inputs, gains),
        failed=(f"{' and '.join(failed)} {'fails' if len(failed) == 1 else 'fail'}" if failed
                else "no controller fails"),
        first_sample=first_sample,
        smc_status="runs" if smc is not None and smc["status"] == "ok" else "fails too",
        smc=fmt(reached(runs).get("ngo-hong-smc")))


def meaning_saturated(inputs, gains, runs):
    any_reached = [c for c, v in reached(runs).items() if v is not None]
    zetas = [ch["damping_ratio"] for ch in inputs.analyses.get("paper", {}).get("channels", [])
             if ch.get("damping_ratio") is not None]
    taus = [r["metrics"].get("w0.decay_time_constant_s") for (sc, c), r in runs.items()
            if sc == "harsh" and c in CONTROLLERS and r["status"] == "ok"]
    taus = [t for t in taus if t is not None]
    t = reached(runs)
    reproduced = (t.get("proposed-asmc") is not None and
                  t["proposed-asmc"] < (t.get("ngo-hong-smc") or math.inf))
    return TEMPLATES.fill(
        "meaning_saturated", gains=gains, limit=f"{inputs.gain(gains, '/force_limit_N'):g}",
        floor=f"{inputs.gain(gains, '/k_star_min_N'):g}",
        zetas=f"{min(zetas):.4f}–{max(zetas):.4f}" if zetas else "(analysis missing)",
        taus=f"{min(taus):.0f}–{max(taus):.0f} s" if taus else "n/a",
        duration=f"{inputs.scenario('harsh', '/simulation/duration_s', gains):g}",
        reached=", ".join(any_reached) if any_reached else "none",
        verdict="reproduced in its ordering" if reproduced else "**not reproducible**", **PAPER)


def placement_text(inputs, gains):
    """The sliding-dynamics poles of a gain set at the nominal rope length, from its analysis."""
    rope = inputs.scenario(inputs.scenario_names[0], "/nominal/rope_length_m", gains)
    channels = [ch for ch in inputs.analyses.get(gains, {}).get("channels", [])
                if ch["rope_length_m"] == rope]
    if not channels:
        return "its sliding-dynamics poles: no analysis given"
    ch = channels[0]
    real = [p["re"] for p in ch["poles"] if p["im"] == 0]
    return (f"sliding-dynamics poles at ωn = {ch['natural_frequency_radps']:.4g} rad/s, "
            f"ζ = {ch['damping_ratio']:.4g}"
            + "".join(f" and {number(float(f'{re:.4g}'))}" for re in real)
            + f" for l = {rope:g} m")


def meaning_retuned(inputs, gains, runs):
    vals = reached(runs)
    holds = (vals and all(v is not None for v in vals.values()) and
             vals.get("proposed-asmc", 1e9) < vals.get("zhu-khayati-asmc", -1) <
             vals.get("ngo-hong-smc", -1))
    return TEMPLATES.fill("meaning_retuned", gains=gains, placement=placement_text(inputs, gains),
                          times=", ".join(f"{c} {seconds(v)}" for c, v in vals.items()),
                          ordering="holds" if holds else "does not hold here either")


def meaning_baselines(inputs, gains, runs):
    """The baselines' rows on `harsh` beside the three laws', or "" when none was run."""
    def times(laws):
        out = []
        for c in laws:
            r = runs.get(("harsh", c))
            if r is None:
                continue
            if r["status"] != "ok":
                out.append(f"{c} failed")
                continue
            m = r["metrics"]
            after = (f" (after the impact {seconds(m.get('w1.t_red_0.02rad_s'))})"
                     if "w1.start_s" in m else "")
            out.append(f"{c} {seconds(m.get('w0.t_red_0.02rad_s'))}{after}")
        return "; ".join(out)
    baselines = times(BASELINES)
    if not baselines:
        return ""
    return TEMPLATES.fill("meaning_baselines", gains=gains, baselines=baselines,
                          laws=times(CONTROLLERS))


def meaning(inputs, have_rig):
    lines = []
    for gains, build in (("paper", meaning_literal), ("paper-saturated", meaning_saturated),
                         ("retuned", meaning_retuned)):
        if gains in inputs.runs:
            lines.append(build(inputs, gains, inputs.runs[gains]))
    if "retuned" in inputs.runs:
        line = meaning_baselines(inputs, "retuned", inputs.runs["retuned"])
        if line:
            lines.append(line)
    lines.append(TEMPLATES.fill("meaning_rig" if have_rig else "meaning_no_rig"))
    return "\n".join(lines)


# ---------------------------------------------------------------------------------------------
# The sections


def results_sections(inputs):
    limits = sorted({inputs.gain(g, "/force_limit_N") for g in inputs.gains
                     if "force_limit_N" in inputs.gains[g]})
    limit = (f"the {limits[0]:g} N limit" if len(limits) == 1 else
             f"the {' / '.join(f'{x:g}' for x in limits)} N limit" if limits else "the force limit")
    sections = []
    for gains, runs in inputs.runs.items():
        starts = sorted({r["metrics"][k] for r in runs.values() for k in r["metrics"]
                         if k.startswith("w") and k.endswith(".start_s")
                         and r["metrics"][k] is not None})
        pulses = {p["start_s"] for s in inputs.scenario_names
                  for p in inputs.present(s, "/disturbances/payload_pulses", gains) or []}
        windows = [f"{starts[0]:g}"] + [
            f"the impact at {t:g} s" if t in pulses else f"t = {t:g} s" for t in starts[1:]]
        sections.append(TEMPLATES.fill("results_section", gains=gains, table=run_table(runs),
                                       windows=", and ".join(windows), limit=limit))
    return "\n\n".join(sections)


def rope_lengths_text(inputs):
    nominal = inputs.common("/nominal/rope_length_m")
    other = {}
    for s in inputs.scenario_names:
        rope = inputs.scenario(s, "/plant/rope_length_m")
        if rope != nominal:
            other.setdefault(rope, []).append(f"`{s}`")
    return ", ".join([f"{nominal:g} m nominal"] +
                     [f"{rope:g} m in {names(where)}" for rope, where in other.items()])


def bound_text(inputs):
    """The bound on the decay rate on σ = 0 for the paper's surface, at the nominal rope."""
    name = "paper" if "paper" in inputs.analyses else next(iter(inputs.analyses), None)
    rope = inputs.common("/nominal/rope_length_m")
    channels = [ch for ch in (inputs.analyses[name]["channels"] if name else [])
                if ch["channel"] == "x-delta" and ch["rope_length_m"] == rope]
    if not channels:
        return "(no `--analysis`)."
    ch = channels[0]
    g = inputs.analyses[name]["gravity_mps2"]
    return TEMPLATES.fill("bound", lambda11=f"{ch['lambda1']:g}", rope=f"{rope:g}",
                          tau=f"{8 * (rope + ch['lambda2']) * ch['lambda1'] / g:.0f}",
                          tau_loose=f"{2 * rope * ch['lambda1'] / g:.0f}")


def ship_text(inputs):
    ship = inputs.common("/ship")
    model = ship.get("model", SCENARIO.default("/ship/model"))
    if model != "harmonics":
        return f"the `{model}` model of the scenarios"
    parts, phased = [], False

    def frequency(f):
        decimals = len(repr(float(f)).split(".")[1].rstrip("0"))
        return f"{f:.{max(2, decimals)}f}"

    for channel, label, unit in (("roll_deg", "roll", "°"), ("pitch_deg", "pitch", "°"),
                                 ("heave_m", "heave", " m")):
        components = (ship.get(channel) or {}).get("harmonics") or []
        if not components:
            parts.append(f"no {label}")
            continue
        terms = []
        for h in components:
            term = f"{h['amplitude']:.1f}{unit}@{frequency(h['frequency_hz'])} Hz"
            phase = h.get("phase_rad", 0)
            if phase:
                term += f" ({'' if phased else 'phase '}{phase:g} rad)"
                phased = True
            terms.append(term)
        parts.append(f"{label} " + " + ".join(terms))
    return ", ".join(parts)


def modelling_values(inputs):
    gain_sets = list(inputs.gains)
    limited = [g for g in gain_sets if "force_limit_N" in inputs.gains[g]]
    floored = [g for g in gain_sets if "k_star_min_N" in inputs.gains[g]]
    force_limits = ", ".join(
        ([f"{names(f'`{g}`' for g in gain_sets if g not in limited)} "
          f"{'has' if len(gain_sets) - len(limited) == 1 else 'have'} none"]
         if len(limited) < len(gain_sets) else []) +
        [f"{names(f'`{g}`' for g in limited if inputs.gain(g, '/force_limit_N') == x)} "
         f"{'uses' if len(limited) == 1 else 'use'} {x:g} N per axis"
         for x in sorted({inputs.gain(g, "/force_limit_N") for g in limited})])
    floors = sorted({inputs.gain(g, "/k_star_min_N") for g in floored})
    k_star_floor = (f"{names(f'`{g}`' for g in floored)} "
                    f"{'floors' if len(floored) == 1 else 'floor'} it at "
                    f"{' / '.join(f'{x:g}' for x in floors)}" if floored
                    else "No gain set floors it")
    boundary = inputs.common_gain("/boundary_layer")
    pulse_at = inputs.first_scenario(
        lambda s: bool(inputs.present(s, "/disturbances/payload_pulses")))
    if pulse_at:
        p = inputs.present(pulse_at, "/disturbances/payload_pulses")[0]
        impact = (f"{p.get('shape', 'rectangular')} payload force pulse of {p['duration_s']:g} s, "
                  f"peak ({', '.join(number(x) for x in p['peak_N'])}) N in the inertial frame "
                  f"at {p['start_s']:g} s")
    else:
        impact = "none in these scenarios"
    keys = ("payload_mass_kg", "rope_length_m")
    uncertain = inputs.first_scenario(lambda s: any(
        inputs.scenario(s, f"/plant/{k}") != inputs.scenario(s, f"/nominal/{k}") for k in keys))
    if uncertain:
        truth = [inputs.scenario(uncertain, f"/plant/{k}") for k in keys]
        model = [inputs.scenario(uncertain, f"/nominal/{k}") for k in keys]
        uncertainty = (f"true m_p = {truth[0]:g} kg, l = {truth[1]:g} m; the controllers keep "
                       f"{model[0]:g} kg, {model[1]:g} m")
    else:
        uncertainty = "none in these scenarios"
    swing = inputs.first_scenario(lambda s: any(
        inputs.scenario(s, f"/initial/{k}") for k in ("delta_rad", "theta_rad")))
    initial_swing = (f"δ(0) = {number(inputs.scenario(swing, '/initial/delta_rad'))}, θ(0) = "
                     f"{number(inputs.scenario(swing, '/initial/theta_rad'))} rad" if swing
                     else "none in these scenarios")
    period = inputs.common("/simulation/sample_period_s")
    delays = sorted({inputs.gain(g, "/delay_samples") for g in gain_sets})
    delay = ("no delay" if delays == [0] else
             f"{' / '.join(str(d) for d in delays)} samples of delay")
    noisy = [s for s in inputs.scenario_names if inputs.present(s, "/sensors") is not None]
    return dict(
        ship_record=ship_text(inputs),
        force_limits=force_limits,
        k_star_floor=k_star_floor,
        epsilon_factor=f"{inputs.common_gain('/epsilon_factor'):g}",
        kappa=", ".join(f"{x:g}" for x in inputs.common_gain("/kappa")),
        anti_windup="anti-windup" if inputs.common_gain("/anti_windup") else "no anti-windup",
        reference_acceleration=("includes" if inputs.common_gain("/include_reference_acceleration")
                                else "omits"),
        boundary_layer=(f"{boundary[0]:g} per axis" if len(set(boundary)) == 1 else
                        f"({', '.join(f'{x:g}' for x in boundary)})"),
        impact=impact,
        uncertainty=uncertainty,
        initial_swing=initial_swing,
        sample_period=f"{period * 1e3:g} ms",
        delay=delay,
        sensors=("no sensor noise" if not noisy else f"sensor noise in {names(noisy)}"),
        integration=integrator_text(inputs.common, short=False),
        reinit=("ReInit at every input change"
                if inputs.common("/simulation/integrator/reinit_on_input_change")
                else "no ReInit on input changes"))


def figures_text(inputs):
    lines = [TEMPLATES.fill("figure_links", gains=gains) for gains in inputs.runs]
    for gains, runs in inputs.runs.items():
        harsh = [runs[("harsh", c)] for c in CONTROLLERS if ("harsh", c) in runs]
        failed = [r for r in harsh if r["status"] != "ok"]
        if not failed:
            continue
        ok = [SHORT.get(r["controller"], r["controller"]) for r in harsh if r["status"] == "ok"]
        samples = sorted({r["samples"] for r in failed})
        noun = "ASMC failure" if all(r["controller"] in ADAPTIVE for r in failed) else "failure"
        lines.append("\n" + TEMPLATES.fill(
            "figure_failures", gains=gains, failures=count(len(failed), noun),
            time=" / ".join(sorted({f"{r['failure_time_s']:g}" for r in failed})),
            samples=(count(samples[0], "sample") + (" each" if len(failed) > 1 else "")
                     if len(samples) == 1 else
                     " / ".join(str(n) for n in samples) + " samples"),
            others=(f"{ok[0]}'s full run" if len(ok) == 1 else
                    f"the full runs of {names(ok)}" if ok else "no full run")))
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cranebench", required=True,
                    help="the cranebench binary (resolves the scenarios and gain sets of the runs)")
    ap.add_argument("--out", required=True)
    ap.add_argument("--metrics", action="append", default=[], help="GAINS=metrics.json")
    ap.add_argument("--analysis", action="append", default=[], help="GAINS=analysis.json")
    ap.add_argument("--rig", help="results/RIG_EFFECTS.md from scripts/rig_effects.sh, included "
                    "as the section 'Rig effects'")
    ap.add_argument("--set", action="append", default=[], dest="sets", metavar="/POINTER=VALUE",
                    help="a --set the runs were made with (repeatable): the scenarios are "
                    "resolved with it")
    args = ap.parse_args()
    try:
        text = report(args)
    except (ReportError, ResultsError) as e:
        print(f"make_report.py: {e}", file=sys.stderr)
        return 2
    with open(args.out, "w") as f:
        f.write(text + "\n")
    return 0


def pairs(items, option):
    out = []
    for item in items:
        name, sep, path = item.partition("=")
        if not sep or not name or not path:
            raise ReportError(f"{option} {item!r}: expected GAINS=FILE")
        out.append((name, path))
    return out


def report(args):
    rig_text = None
    if args.rig:
        try:
            with open(args.rig, encoding="utf-8") as f:
                rig_text = f.read().rstrip("\n")
        except OSError as e:
            raise ReportError(f"{args.rig}: {e.strerror}") from None
        if not rig_text.startswith("## "):
            raise ReportError(f"{args.rig}: expected a level-2 heading on its first line")
    inputs = Inputs(args.cranebench, pairs(args.metrics, "--metrics"),
                    pairs(args.analysis, "--analysis"), args.sets)
    if not inputs.runs:
        raise ReportError("no --metrics given")
    durations = {inputs.scenario(s, "/simulation/duration_s") for s in inputs.scenario_names}
    return TEMPLATES.fill(
        "document",
        version=inputs.version,
        scenarios=", ".join(f"`{s}`" for s in inputs.scenario_names),
        durations=(f"{durations.pop():g} s each" if len(durations) == 1 else
                   " / ".join(f"{d:g}" for d in sorted(durations)) + " s"),
        sample_rate=f"{1e-3 / inputs.common('/simulation/sample_period_s'):g} kHz",
        integrator=integrator_text(inputs.common, short=True),
        claims=claims(inputs),
        meaning=meaning(inputs, rig_text is not None),
        results=results_sections(inputs),
        rope_lengths=rope_lengths_text(inputs),
        analyses="\n\n".join(TEMPLATES.fill("analysis_section", gains=name,
                                            table=analysis_table(doc))
                             for name, doc in inputs.analyses.items()) or "(no `--analysis`)",
        bound=bound_text(inputs),
        rig=rig_text + "\n\n" if rig_text is not None else "",
        figures=figures_text(inputs),
        **modelling_values(inputs),
        **PAPER)


if __name__ == "__main__":
    sys.exit(main())
