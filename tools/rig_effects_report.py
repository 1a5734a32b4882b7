#!/usr/bin/python3
"""Writes results/RIG_EFFECTS.md from the outputs of scripts/rig_effects.sh.

    /usr/bin/python3 tools/rig_effects_report.py OUT_DIR [--out-file results/RIG_EFFECTS.md]

OUT_DIR/<variant>/ holds, for every variant of scripts/rig_effects.sh, the run's metrics.json and
resolved.json: the scenario and gain set as the binary resolved them for that run (`cranebench
validate SCENARIO --set ... --print-resolved`, with the run's own arguments). Every number in the
text is computed from those files (metrics through python/cranebench_results); what a resolved
document leaves out takes the schema's default (tools/reportlib.py, Defaults). The fixed text is
tools/templates/rig_effects.md.in. Variants that fail or never reach a threshold are named, not
dropped; the damping sweep (damping-*) and the slew limits (rig-rate-*) are the variants present.
"""
import argparse
import glob
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir, "python"))
from cranebench_results import ResultsError, read_metrics  # noqa: E402

import reportlib  # noqa: E402
from reportlib import PAPER_SUPPRESSION_S, ReportError  # noqa: E402

LAWS = ["proposed-asmc", "zhu-khayati-asmc", "ngo-hong-smc"]
SHORT = ["proposed", "Zhu–Khayati", "SMC"]
SCENARIO = reportlib.Defaults("scenario")
GAINS = reportlib.Defaults("gain-set")
TEMPLATES = reportlib.Templates("rig_effects.md.in")


class Variants:
    """OUT/<name>/: the runs by controller (metrics.json) and the resolved scenario and gains."""

    def __init__(self, out):
        self.out = out
        self._runs, self._docs = {}, {}

    def runs(self, name):
        if name not in self._runs:
            table = read_metrics(os.path.join(self.out, name, "metrics.json"))
            self._runs[name] = {r["controller"]: r for r in table}
        return self._runs[name]

    def resolved(self, name):
        if name not in self._docs:
            self._docs[name] = reportlib.read_resolved(
                os.path.join(self.out, name, "resolved.json"))
        return self._docs[name]

    def scenario(self, name, pointer):
        return SCENARIO.get(self.resolved(name)["scenario"], pointer)

    def gain(self, name, pointer):
        return GAINS.get(self.resolved(name)["gains"], pointer)

    def family(self, prefix, pointer):
        """The variants named PREFIX*, as (value of `pointer` in the resolved scenario, name),
        sorted by that value."""
        names = [os.path.basename(os.path.dirname(p))
                 for p in glob.glob(os.path.join(glob.escape(self.out), prefix + "*",
                                                 "metrics.json"))]
        return sorted((float(self.scenario(n, pointer)), n) for n in names
                      if is_number(n[len(prefix):]))

    def metric(self, name, law, key):
        r = self.runs(name)[law]
        return r["metrics"].get(key) if r["status"] == "ok" else None


def fmt(v, digits=1, none="never"):
    return none if v is None else f"{v:.{digits}f}"


def num(v, spec):
    """format(v, spec), or n/a for a value a run did not give (failed, or too short)."""
    return "n/a" if v is None else format(v, spec)


def ratio(a, b):
    return None if a is None or b is None or b == 0 else a / b


def add(*values):
    return None if None in values else sum(values)


def table(variants, rows):
    lines = [TEMPLATES.fill("table_header")]
    for label, name in rows:
        runs = variants.runs(name)
        for law in LAWS:
            r = runs[law]
            m = r["metrics"]
            if r["status"] != "ok":
                lines.append(f"| {label} | {law} | **{r['status']}** at {r['failure_time_s']:.2f} s: "
                             f"{r['reason']} | — | — | — | — | — | — | — | — |")
                continue
            lines.append(
                f"| {label} | {law} | ok | {fmt(m['w0.t_red_0.02rad_s'])} | "
                f"{fmt(m['w0.t_red_0.05rad_s'])} | {fmt(m['w0.t_red_10pct_s'])} | "
                f"{fmt(m['w0.decay_time_constant_s'], none='n/a')} | "
                f"{fmt(m.get('w1.t_red_0.02rad_s'))} | {m['rms_tracking_error_after_5s_m']:.4f} | "
                f"{m['rms_ux_N']:.1f}, {m['rms_uy_N']:.1f} | "
                f"{m['chattering_ux_N_per_s'] + m['chattering_uy_N_per_s']:.0f} |")
    return "\n".join(lines)


def span(variants, name, key):
    values = [variants.metric(name, law, key) for law in LAWS]
    values = [v for v in values if v is not None]
    return (min(values), max(values)) if values else (None, None)


def ranking(variants, name, key):
    values = [(variants.metric(name, law, key), law) for law in LAWS]
    ordered = sorted(values, key=lambda p: math.inf if p[0] is None else p[0])
    return " < ".join(f"{law} {fmt(v)}" for v, law in ordered)


def needed_damping(variants, sweep, threshold):
    """Per law: (c_s below, its t_red, c_s at or above, its t_red) bracketing t_red(0.02 rad) =
    threshold on the sweep; the first pair is None when the smallest value already reaches it."""
    result = {}
    for law in LAWS:
        result[law] = None
        previous = (None, None)
        for cs, name in sweep:
            t = variants.metric(name, law, "w0.t_red_0.02rad_s")
            if t is not None and t <= threshold:
                result[law] = (previous[0], previous[1], cs, t)
                break
            previous = (cs, t)
    return result


def is_number(text):
    try:
        float(text)
    except ValueError:
        return False
    return True


def samples(n, words=True):
    """'one sample', 'two samples' (words) or '1 sample', '2 samples'."""
    count = {1: "one", 2: "two", 3: "three"}.get(n, str(n)) if words else str(n)
    return f"{count} sample{'' if n == 1 else 's'}"


def tolerance_text(value):
    return f"{value:g}".replace("e-0", "e-")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out")
    ap.add_argument("--out-file", default="results/RIG_EFFECTS.md")
    args = ap.parse_args()
    try:
        text = report(Variants(args.out))
    except (ReportError, ResultsError) as e:
        print(f"rig_effects_report.py: {e}", file=sys.stderr)
        return 2
    with open(args.out_file, "w") as f:
        f.write(text + "\n")
    print(f"wrote {args.out_file}")
    return 0


def report(v):
    def rig(pointer):
        """A value of rig-harsh as the "rig" variant ran it (resolved, or the default)."""
        return v.scenario("rig", pointer)

    # The truth of the rig (harsh's payload, rope, height and gravity): the swing damping c_s
    # gives the free pendulum ζ = c_s / (2 m_p l² ω_n) and an amplitude time constant 2 m_p l² / c_s.
    m_p = rig("/plant/payload_mass_kg")
    rope = rig("/plant/rope_length_m")
    height = rig("/plant/crane_height_m")
    g = rig("/plant/gravity_mps2")
    zeta_per_cs = 1.0 / (2.0 * m_p * rope * rope * math.sqrt(g / rope))
    tau_times_cs = 2.0 * m_p * rope * rope
    cs_rig = float(rig("/plant/swing_damping_Nmsprad"))
    # The damping sweep: rig-harsh itself, then the damping-* variants.
    sweep = [(cs_rig, "rig")] + v.family("damping-", "/plant/swing_damping_Nmsprad")
    rates = v.family("rig-rate-", "/actuator/rate_limit_N_per_s")
    paper_fast = PAPER_SUPPRESSION_S["proposed-asmc"]
    paper_slow = PAPER_SUPPRESSION_S["ngo-hong-smc"]

    s0 = math.hypot(v.scenario("rigid", "/initial/delta_rad"),
                    v.scenario("rigid", "/initial/theta_rad"))
    # Envelope e^{-t/τ} from s0 to 0.02 rad: t = τ ln(s0 / 0.02).
    tau_for_fast = ratio(paper_fast, math.log(s0 / 0.02))
    tau_for_slow = ratio(paper_slow, math.log(s0 / 0.02))

    tau_rigid = span(v, "rigid", "w0.decay_time_constant_s")
    tau_rig = span(v, "rig", "w0.decay_time_constant_s")
    tau_damping = span(v, "damping-only", "w0.decay_time_constant_s")
    tau_friction = span(v, "friction-only", "w0.decay_time_constant_s")
    tau_sensors = span(v, "sensors-only", "w0.decay_time_constant_s")
    t10_rig = span(v, "rig", "w0.t_red_10pct_s")
    need_fast = needed_damping(v, sweep, paper_fast)
    need_slow = needed_damping(v, sweep, paper_slow)
    smc_rms = [v.metric(name, "ngo-hong-smc", key) for name in ("rigid", "sensors-only")
               for key in ("rms_ux_N", "rms_uy_N")]

    def chattering(name, law):
        return add(v.metric(name, law, "chattering_ux_N_per_s"),
                   v.metric(name, law, "chattering_uy_N_per_s"))

    chatter_ratio = [ratio(chattering("sensors-only", law), chattering("rigid", law))
                     for law in LAWS]
    n_phi = float(rig("/sensors/ship_noise_std_rad"))
    group_rms = {}
    for name in ("sensors-trolley", "sensors-angles", "sensors-ship"):
        group_rms[name] = (f"{num(v.metric(name, 'ngo-hong-smc', 'rms_ux_N'), '.1f')}, "
                           f"{num(v.metric(name, 'ngo-hong-smc', 'rms_uy_N'), '.1f')}")
    retuned = span(v, "rig-retuned", "w0.t_red_0.02rad_s")
    retuned_fastest = min(LAWS, key=lambda law: v.metric("rig-retuned", law,
                                                         "w0.t_red_0.02rad_s") or math.inf)
    retuned_chatter = [ratio(chattering("rig-retuned", law), chattering("rigid-retuned", law))
                       for law in LAWS]
    max_k = v.metric("rig", "proposed-asmc", "max_k_N")
    ok_rates = [r for r, name in rates
                if all(v.runs(name)[law]["status"] == "ok" for law in LAWS[:2])]
    failing_rates = [r for r, _ in rates if r not in ok_rates]
    limit_n = v.gain("rig", "/force_limit_N")
    if ok_rates and failing_rates:
        slowest_ok = (f"faster than {max(failing_rates) / 1000:g} kN/s (where they fail); of the "
                      f"rates tried, {ok_rates[0] / 1000:g} kN/s ({limit_n:g} N in "
                      f"{limit_n / ok_rates[0] * 1000:g} ms) is enough")
    elif ok_rates:
        slowest_ok = f"no faster than {ok_rates[0] / 1000:g} kN/s (all rates tried work)"
    elif rates:
        slowest_ok = f"faster than {rates[-1][0] / 1000:g} kN/s (the fastest tried)"
    else:
        raise ReportError(f"{v.out}: no rig-rate-* variant (scripts/rig_effects.sh runs them)")
    rigid_delay_fails = any(v.runs("rigid-delay-1")[law]["status"] != "ok" for law in LAWS[:2])
    delay = {name: int(v.gain(name, "/delay_samples")) for name in ("rigid-delay-1", "rig-delay-1")}
    t10 = {law: v.metric("rig", law, "w0.t_red_10pct_s") for law in LAWS}
    first_window = ("none of them" if all(v.metric("rig", law, "w0.t_red_0.02rad_s") is None
                                          for law in LAWS)
                    else ranking(v, "rig", "w0.t_red_0.02rad_s") + " s")
    proposed_note = ("" if None in t10.values() else
                     ", and the proposed ASMC is the slowest"
                     if t10["proposed-asmc"] == max(t10.values()) else
                     ", and the proposed ASMC is not the fastest"
                     if t10["proposed-asmc"] != min(t10.values()) else "")
    paper_order = ("appears, not its times"
                   if None not in t10.values() and
                   t10["proposed-asmc"] < t10["zhu-khayati-asmc"] < t10["ngo-hong-smc"]
                   else "does not appear")
    spreads, partial = [], []
    for cs, name in sweep[1:]:
        reached = {law: v.metric(name, law, "w0.t_red_0.02rad_s") for law in LAWS}
        values = [t for t in reached.values() if t is not None]
        if len(values) == len(LAWS):
            spreads.append(max(values) / min(values))
        elif values:
            who = ", ".join(f"{law} ({fmt(t)} s)" for law, t in reached.items() if t is not None)
            verb = "reaches" if len(values) == 1 else "reach"
            partial.append(f"c_s = {cs:g}, where only {who} {verb} it")
    spread_text = (f"where all three reach 0.02 rad within the first window, the slowest law is at "
                   f"most {100 * (max(spreads) - 1):.0f} % slower than the fastest"
                   if spreads else "no swept value lets all three reach 0.02 rad")
    if partial:
        spread_text += " (not counted: " + "; ".join(partial) + ")"
    paper_ratio = paper_slow / paper_fast
    # The share of the rig's shortening of τ that the swing damping alone gives, per law.
    shares = []
    for law in LAWS:
        tau = {name: v.metric(name, law, "w0.decay_time_constant_s")
               for name in ("rigid", "damping-only", "rig")}
        if None not in tau.values():
            shares.append(ratio(tau["rigid"] - tau["damping-only"], tau["rigid"] - tau["rig"]))
    shares = [x for x in shares if x is not None]
    damping_share = ("Part of it" if not shares else "Almost all of it" if min(shares) >= 0.9
                     else f"{100 * min(shares):.0f}–{100 * max(shares):.0f} % of it")

    def range_text(lo_hi):
        lo, hi = lo_hi
        return fmt(lo) if fmt(lo) == fmt(hi) else f"{fmt(lo)}–{fmt(hi)}"

    def per_law(values):
        return ", ".join(("n/a" if x is None else f"{x:.{0 if x >= 100 else 1}f}×") + f" ({short})"
                         for short, x in zip(SHORT, values))

    def factor_text(a, b):
        return "n/a" if None in (a, b) else f"{a[0] / b[1]:.1f}–{a[1] / b[0]:.1f}"

    def cs_text(bracket):
        if bracket is None:
            return f"none of the swept values (up to {sweep[-1][0]:g} N m s/rad)"
        lo, t_lo, hi, t_hi = bracket
        free = lambda cs: (f"{cs:g} N m s/rad (free-swing ζ = {cs * zeta_per_cs:.3f}, amplitude "
                           f"time constant {tau_times_cs / cs:.1f} s; t_red {fmt(t_hi)} s)")
        if lo is None:
            return "c_s = " + free(hi)
        return (f"c_s between {lo:g} (t_red {'never' if t_lo is None else fmt(t_lo) + ' s'}) "
                "and " + free(hi))

    def rate_label(rate):
        return f"{rate / 1000:g} kN/s"

    failures = []
    for name, label in ([("rigid-delay-1", f"harsh (rigid) with {samples(delay['rigid-delay-1'])} of delay"),
                         ("rig-delay-1", f"rig-harsh with {samples(delay['rig-delay-1'])} of delay")] +
                        [(name, f"rig-harsh behind a {rate_label(r)} slew limit")
                         for r, name in rates]):
        runs = v.runs(name)
        failed = [f"{law} at {runs[law]['failure_time_s']:.2f} s" for law in LAWS
                  if runs[law]["status"] != "ok"]
        failures.append(f"{label}: " + ("all three run" if not failed
                                         else "fails " + ", ".join(failed)))
    rig_failed = [law for law in LAWS if v.runs("rig")[law]["status"] != "ok"]
    rig_delay = int(v.gain("rig", "/delay_samples"))
    rig_rate = v.resolved("rig")["scenario"].get("actuator", {}).get("rate_limit_N_per_s")
    actuator = ", ".join(
        [f"{samples(rig_delay)} of actuator delay" if rig_delay else "no actuator delay"] +
        [f"a {rate_label(rig_rate)} slew limit" if rig_rate is not None else "no slew limit"])
    if actuator == "no actuator delay, no slew limit":
        actuator = "no actuator delay or slew limit"
    integrator = v.scenario("rigid", "/simulation/integrator/method")
    rig_gains = v.resolved("rig")["scenario"].get("gains", SCENARIO.default("/gains"))
    # The metric windows (from t = 0 and from the impact), as the runs report them.
    windows = next(iter(v.runs("rig").values()))["metrics"]

    coulomb = rig("/plant/trolley_coulomb_friction_N")

    def pair(values, digits):
        return ", ".join(num(x, f".{digits}f") for x in values)

    return TEMPLATES.fill(
        "document",
        gains_name=rig_gains,
        limit_n=f"{limit_n:g}",
        k_star_min=f"{v.gain('rig', '/k_star_min_N'):g}",
        duration=f"{v.scenario('rigid', '/simulation/duration_s'):g}",
        rate_khz=f"{1e-3 / v.scenario('rigid', '/simulation/sample_period_s'):g}",
        integrator=(("CVODE " + integrator.capitalize() if integrator in ("adams", "bdf")
                     else f"`{integrator}`") + " rtol " + tolerance_text(
                         v.scenario("rigid", "/simulation/integrator/relative_tolerance"))),
        w0_start=num(windows.get("w0.start_s"), "g"),
        w0_end=num(windows.get("w0.end_s"), "g"),
        impact=num(windows.get("w1.start_s"), "g"),
        viscous=str(rig("/plant/trolley_viscous_friction_Nspm")),
        coulomb=str(coulomb),
        coulomb_pct=f"{100 * coulomb / (rig('/plant/trolley_mass_kg') * g):.0f}",
        smoothing_mmps=f"{rig('/plant/coulomb_smoothing_mps') * 1000:g}",
        cs_rig=str(rig("/plant/swing_damping_Nmsprad")),
        zeta_rig=f"{cs_rig * zeta_per_cs:.4f}",
        payload=f"{m_p:g}",
        rope=f"{rope:g}",
        tau_free_rig=f"{tau_times_cs / cs_rig:.0f}",
        trolley_count_um=f"{rig('/sensors/quantization/x_m') * 1e6:g}",
        trolley_jitter_um=f"{rig('/sensors/noise_std/x_m') * 1e6:g}",
        counts_per_turn=f"{2 * math.pi / rig('/sensors/quantization/delta_rad'):.0f}",
        angle_count=f"{rig('/sensors/quantization/delta_rad'):g}",
        angle_jitter=f"{rig('/sensors/noise_std/delta_rad'):g}",
        imu_noise=f"{n_phi:g}",
        filter_hz=f"{rig('/sensors/velocity_filter_hz'):g}",
        actuator=actuator,
        table_effects=table(v, [("harsh (rigid)", "rigid"), ("rig-harsh (all)", "rig"),
                                ("friction only", "friction-only"),
                                ("swing damping only", "damping-only"),
                                ("sensors only", "sensors-only"),
                                ("trolley encoders only", "sensors-trolley"),
                                ("angle encoders only", "sensors-angles"),
                                ("IMU noise only", "sensors-ship")]),
        zeta_per_cs=f"{zeta_per_cs:.3f}",
        table_damping=table(v, [(f"c_s = {cs:g}", name) for cs, name in sweep[1:]]),
        table_actuator=table(v, [(f"harsh (rigid) + {samples(delay['rigid-delay-1'], False)} delay",
                                  "rigid-delay-1"),
                                 (f"rig-harsh + {samples(delay['rig-delay-1'], False)} delay",
                                  "rig-delay-1")] +
                             [(f"rig-harsh + {rate_label(r)} slew limit", name)
                              for r, name in rates] +
                             # The same on the reference integrator, when the script ran it.
                             [(f"rig-harsh + {rate_label(r)} slew limit, reference integrator",
                               "reference-rate-%g" % r)
                              for r, _ in rates
                              if os.path.isdir(os.path.join(v.out, "reference-rate-%g" % r))]),
        table_retuned=table(v, [("harsh (rigid), retuned", "rigid-retuned"),
                                ("rig-harsh, retuned", "rig-retuned")]),
        rig_runs=("All three laws run." if not rig_failed else
                  f"{' and '.join(rig_failed)} fail{'s' if len(rig_failed) == 1 else ''}."),
        rank_t10=ranking(v, "rig", "w0.t_red_10pct_s"),
        rank_tau=ranking(v, "rig", "w0.decay_time_constant_s"),
        rank_impact=ranking(v, "rig", "w1.t_red_0.02rad_s"),
        first_window=first_window,
        t10_spread_pct=num(None if ratio(t10_rig[1], t10_rig[0]) is None
                           else 100 * (t10_rig[1] / t10_rig[0] - 1), ".0f"),
        proposed_note=proposed_note,
        paper_proposed_s=f"{paper_fast:g}",
        paper_smc_s=f"{paper_slow:g}",
        paper_order=paper_order,
        tau_rigid=range_text(tau_rigid),
        tau_rig=range_text(tau_rig),
        factor=factor_text(tau_rigid if None not in tau_rigid else None,
                           tau_rig if None not in tau_rig else None),
        damping_share=damping_share,
        tau_damping=range_text(tau_damping),
        damping_same=(", the same for all three laws"
                      if fmt(tau_damping[0]) == fmt(tau_damping[1]) else ""),
        tau_friction=range_text(tau_friction),
        tau_sensors=range_text(tau_sensors),
        s0=f"{s0:.3f}",
        s0_ratio=f"{s0 / 0.02:.1f}",
        n_tau=f"{math.log(s0 / 0.02):.2f}",
        tau_for_proposed=num(tau_for_fast, ".1f"),
        tau_for_smc=num(tau_for_slow, ".1f"),
        speedup_proposed=num(ratio(tau_rigid[0], tau_for_fast), ".0f"),
        speedup_smc=num(ratio(tau_rigid[0], tau_for_slow), ".0f"),
        need_fast_proposed=cs_text(need_fast["proposed-asmc"]),
        need_fast_smc=cs_text(need_fast["ngo-hong-smc"]),
        need_slow_proposed=cs_text(need_slow["proposed-asmc"]),
        need_slow_smc=cs_text(need_slow["ngo-hong-smc"]),
        spread_text=spread_text,
        spread_verdict="never" if not spreads or max(spreads) < paper_ratio else "reaching",
        paper_ratio=f"{paper_ratio:.1f}",
        smc_rms_exact=pair(smc_rms[:2], 1),
        smc_rms_noisy=pair(smc_rms[2:], 1),
        chatter_ratios=per_law(chatter_ratio),
        rms_trolley=group_rms["sensors-trolley"],
        rms_angles=group_rms["sensors-angles"],
        rms_ship=group_rms["sensors-ship"],
        n_phi=f"{n_phi:g}",
        y_shift_mm=f"{height * n_phi * 1000:.2f}",
        h=f"{height:g}",
        lambda1=", ".join(f"{x:g}" for x in v.gain("rig", "/lambda1")),
        k_over_phi=", ".join(f"{k / phi:g}" for k, phi in zip(v.gain("rig", "/k_smc_N"),
                                                            v.gain("rig", "/boundary_layer"))),
        failures="; ".join(failures),
        max_k=num(max_k, ".1e"),
        rigid_delay_note=(f", and on the rigid harsh plant {samples(delay['rigid-delay-1'])} of delay "
                          "already does" if rigid_delay_fails else ""),
        slowest_ok=slowest_ok,
        retuned_name=v.resolved("rig-retuned")["scenario"]["gains"],
        retuned_range=f"{fmt(retuned[0])}–{fmt(retuned[1])}",
        retuned_fastest=retuned_fastest,
        retuned_chatter=per_law(retuned_chatter))


if __name__ == "__main__":
    sys.exit(main())
