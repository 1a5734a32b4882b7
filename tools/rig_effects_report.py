#!/usr/bin/env python3
"""Writes results/RIG_EFFECTS.md from the metrics.json files of scripts/rig_effects.sh.

    tools/rig_effects_report.py OUT_DIR [--out-file results/RIG_EFFECTS.md]

Every measured number in the text is computed from OUT_DIR/<variant>/metrics.json. The rig's
assumptions, the payload, rope, crane height, force limit and gains quoted are read from the shipped
files (scenarios/rig-harsh.json, scenarios/harsh.json and scenarios/gains/paper-saturated.json with
their `extends` applied). Variants that fail or never reach a threshold are named, not dropped.
"""
import argparse
import json
import math
import os

LAWS = ["proposed-asmc", "zhu-khayati-asmc", "ngo-hong-smc"]
SHORT = ["proposed", "Zhu–Khayati", "SMC"]


def merge_patch(target, patch):
    """RFC 7386, as the loader applies `extends`."""
    if not isinstance(patch, dict):
        return patch
    result = dict(target) if isinstance(target, dict) else {}
    for key, value in patch.items():
        if value is None:
            result.pop(key, None)
        else:
            result[key] = merge_patch(result.get(key), value)
    return result


def resolved(path):
    """A scenario or gain-set file with its `extends` chain applied (file names relative to it)."""
    with open(path) as f:
        doc = json.load(f)
    parents = doc.pop("extends", [])
    base = {}
    for parent in [parents] if isinstance(parents, str) else parents:
        name = parent if parent.endswith(".json") else parent + ".json"
        base = merge_patch(base, resolved(os.path.join(os.path.dirname(path), name)))
    return merge_patch(base, doc)


HARSH = resolved("scenarios/harsh.json")
GAINS = resolved("scenarios/gains/paper-saturated.json")
# harsh's true payload and rope: the swing damping c_s gives the free pendulum
# ζ = c_s / (2 m_p l² ω_n) and an amplitude time constant 2 m_p l² / c_s.
M_P = HARSH["plant"]["payload_mass_kg"]
L = HARSH["plant"]["rope_length_m"]
H = HARSH["plant"]["crane_height_m"]
G = HARSH["plant"].get("gravity_mps2", 9.81)  # the loader's default
ZETA_PER_CS = 1.0 / (2.0 * M_P * L * L * math.sqrt(G / L))
TAU_TIMES_CS = 2.0 * M_P * L * L
DAMPING_SWEEP = ["0.004", "0.008", "0.02", "0.05", "0.12"]  # 0.004 is rig-harsh itself


def load(out, name):
    with open(f"{out}/{name}/metrics.json") as f:
        return {r["controller"]: r for r in json.load(f)["runs"]}


def fmt(v, digits=1, none="never"):
    return none if v is None else f"{v:.{digits}f}"


def table(out, rows):
    lines = ["| variant | controller | status | t_red 0.02 rad [s] | t_red 0.05 rad [s] | "
             "t_red 10 % peak [s] | decay τ [s] | after impact: t_red 0.02 rad [s] | "
             "RMS track. err. > 5 s [m] | RMS u (x, y) [N] | chattering (x+y) [N/s] |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for label, name in rows:
        runs = load(out, name)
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


def metric(out, name, law, key):
    r = load(out, name)[law]
    return r["metrics"].get(key) if r["status"] == "ok" else None


def span(out, name, key):
    values = [metric(out, name, law, key) for law in LAWS]
    values = [v for v in values if v is not None]
    return (min(values), max(values)) if values else (None, None)


def ranking(out, name, key):
    values = [(metric(out, name, law, key), law) for law in LAWS]
    ordered = sorted(values, key=lambda p: math.inf if p[0] is None else p[0])
    return " < ".join(f"{law} {fmt(v)}" for v, law in ordered)


def needed_damping(out, threshold):
    """Per law: (c_s below, its t_red, c_s at or above, its t_red) bracketing t_red(0.02 rad) =
    threshold on the sweep; the first pair is None when the smallest value already reaches it."""
    result = {}
    for law in LAWS:
        result[law] = None
        previous = (None, None)
        for cs in DAMPING_SWEEP:
            name = "rig" if cs == "0.004" else f"damping-{cs}"
            t = metric(out, name, law, "w0.t_red_0.02rad_s")
            if t is not None and t <= threshold:
                result[law] = (previous[0], previous[1], float(cs), t)
                break
            previous = (float(cs), t)
    return result


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out")
    ap.add_argument("--out-file", default="results/RIG_EFFECTS.md")
    args = ap.parse_args()
    out = args.out
    rig = resolved("scenarios/rig-harsh.json")
    initial = HARSH["initial"]
    s0 = math.hypot(initial["delta_rad"], initial["theta_rad"])
    # Envelope e^{-t/τ} from s0 to 0.02 rad: t = τ ln(s0 / 0.02).
    tau_for_6 = 6.0 / math.log(s0 / 0.02)
    tau_for_16 = 16.0 / math.log(s0 / 0.02)

    tau_rigid = span(out, "rigid", "w0.decay_time_constant_s")
    tau_rig = span(out, "rig", "w0.decay_time_constant_s")
    tau_damping = span(out, "damping-only", "w0.decay_time_constant_s")
    tau_friction = span(out, "friction-only", "w0.decay_time_constant_s")
    tau_sensors = span(out, "sensors-only", "w0.decay_time_constant_s")
    t10_rig = span(out, "rig", "w0.t_red_10pct_s")
    impact_rig = span(out, "rig", "w1.t_red_0.02rad_s")
    need6 = needed_damping(out, 6.0)
    need16 = needed_damping(out, 16.0)
    smc_rms = (metric(out, "rigid", "ngo-hong-smc", "rms_ux_N"),
               metric(out, "rigid", "ngo-hong-smc", "rms_uy_N"),
               metric(out, "sensors-only", "ngo-hong-smc", "rms_ux_N"),
               metric(out, "sensors-only", "ngo-hong-smc", "rms_uy_N"))
    chatter_ratio = []
    for law in LAWS:
        exact = (metric(out, "rigid", law, "chattering_ux_N_per_s") +
                 metric(out, "rigid", law, "chattering_uy_N_per_s"))
        noisy = (metric(out, "sensors-only", law, "chattering_ux_N_per_s") +
                 metric(out, "sensors-only", law, "chattering_uy_N_per_s"))
        chatter_ratio.append(noisy / exact)
    n_phi = float(rig["sensors"]["ship_noise_std_rad"])
    group_rms = {}
    for name in ("sensors-trolley", "sensors-angles", "sensors-ship"):
        group_rms[name] = (f"{metric(out, name, 'ngo-hong-smc', 'rms_ux_N'):.1f}, "
                           f"{metric(out, name, 'ngo-hong-smc', 'rms_uy_N'):.1f}")
    retuned = span(out, "rig-retuned", "w0.t_red_0.02rad_s")
    retuned_fastest = min(LAWS, key=lambda law: metric(out, "rig-retuned", law,
                                                        "w0.t_red_0.02rad_s") or math.inf)
    retuned_chatter = [
        (metric(out, "rig-retuned", law, "chattering_ux_N_per_s") +
         metric(out, "rig-retuned", law, "chattering_uy_N_per_s")) /
        (metric(out, "rigid-retuned", law, "chattering_ux_N_per_s") +
         metric(out, "rigid-retuned", law, "chattering_uy_N_per_s")) for law in LAWS]
    max_k = metric(out, "rig", "proposed-asmc", "max_k_N")
    rates = (1000, 5000, 20000)
    ok_rates = [r for r in rates
                if all(load(out, f"rig-rate-{r}")[law]["status"] == "ok" for law in LAWS[:2])]
    failing_rates = [r for r in rates if r not in ok_rates]
    limit_n = GAINS["force_limit_N"]
    if ok_rates and failing_rates:
        slowest_ok = (f"faster than {max(failing_rates) / 1000:g} kN/s (where they fail); of the "
                      f"rates tried, {ok_rates[0] / 1000:g} kN/s ({limit_n:g} N in "
                      f"{limit_n / ok_rates[0] * 1000:g} ms) is enough")
    elif ok_rates:
        slowest_ok = f"no faster than {ok_rates[0] / 1000:g} kN/s (all rates tried work)"
    else:
        slowest_ok = f"faster than {rates[-1] / 1000:g} kN/s (the fastest tried)"
    rigid_delay_fails = any(load(out, "rigid-delay-1")[law]["status"] != "ok"
                            for law in LAWS[:2])
    t10 = {law: metric(out, "rig", law, "w0.t_red_10pct_s") for law in LAWS}
    first_window = ("none of them" if all(metric(out, "rig", law, "w0.t_red_0.02rad_s") is None
                                          for law in LAWS)
                    else ranking(out, "rig", "w0.t_red_0.02rad_s") + " s")
    proposed_note = (", and the proposed ASMC is the slowest"
                     if t10["proposed-asmc"] == max(t10.values()) else
                     ", and the proposed ASMC is not the fastest"
                     if t10["proposed-asmc"] != min(t10.values()) else "")
    spreads, partial = [], []
    for cs in DAMPING_SWEEP[1:]:
        name = f"damping-{cs}"
        reached = {law: metric(out, name, law, "w0.t_red_0.02rad_s") for law in LAWS}
        values = [v for v in reached.values() if v is not None]
        if len(values) == len(LAWS):
            spreads.append(max(values) / min(values))
        elif values:
            who = ", ".join(f"{law} ({fmt(v)} s)" for law, v in reached.items() if v is not None)
            verb = "reaches" if len(values) == 1 else "reach"
            partial.append(f"c_s = {cs}, where only {who} {verb} it")
    spread_text = (f"where all three reach 0.02 rad within the first window, the slowest law is at "
                   f"most {100 * (max(spreads) - 1):.0f} % slower than the fastest"
                   if spreads else "no swept value lets all three reach 0.02 rad")
    if partial:
        spread_text += " (not counted: " + "; ".join(partial) + ")"
    cs_rig = float(rig["plant"]["swing_damping_Nmsprad"])
    decay_factor = (tau_rigid[0] / tau_rig[1], tau_rigid[1] / tau_rig[0])

    def range_text(lo_hi):
        lo, hi = lo_hi
        return fmt(lo) if fmt(lo) == fmt(hi) else f"{fmt(lo)}–{fmt(hi)}"

    def per_law(values):
        return ", ".join(f"{v:.{0 if v >= 100 else 1}f}× ({short})" for short, v in zip(SHORT, values))

    def cs_text(bracket):
        if bracket is None:
            return "none of the swept values (up to 0.12 N m s/rad)"
        lo, t_lo, hi, t_hi = bracket
        free = lambda cs: (f"{cs:g} N m s/rad (free-swing ζ = {cs * ZETA_PER_CS:.3f}, amplitude "
                           f"time constant {TAU_TIMES_CS / cs:.1f} s; t_red {fmt(t_hi)} s)")
        if lo is None:
            return "c_s = " + free(hi)
        return f"c_s between {lo:g} (t_red {fmt(t_lo)} s) and " + free(hi)

    failures = []
    for name, label in [("rigid-delay-1", "harsh (rigid) with one sample of delay"),
                        ("rig-delay-1", "rig-harsh with one sample of delay"),
                        ("rig-rate-1000", "rig-harsh behind a 1 kN/s slew limit"),
                        ("rig-rate-5000", "rig-harsh behind a 5 kN/s slew limit"),
                        ("rig-rate-20000", "rig-harsh behind a 20 kN/s slew limit")]:
        runs = load(out, name)
        failed = [f"{law} at {runs[law]['failure_time_s']:.2f} s" for law in LAWS
                  if runs[law]["status"] != "ok"]
        failures.append(f"{label}: " + ("all three run" if not failed
                                         else "fails " + ", ".join(failed)))

    text = f"""## Rig effects: how much of the paper's swing reduction can a laboratory rig explain?

Regenerate with `bash scripts/rig_effects.sh build out/rig-effects` (after a build; it runs every
variant below through `cranebench run … --trace-every 0` and writes this file with
`tools/rig_effects_report.py`). The headline run alone is
`cranebench run scenarios/rig-harsh.json --out /tmp/rig`. Gains `paper-saturated` ((37)/(39),
{limit_n:g} N force limit, K* ≥ 0) unless a row says otherwise; {HARSH["simulation"]["duration_s"]:g} s, {1e-3 / HARSH["simulation"]["sample_period_s"]:g} kHz, CVODE {HARSH["simulation"]["integrator"]["method"].capitalize()} rtol {f'{HARSH["simulation"]["integrator"]["relative_tolerance"]:g}'.replace("e-0", "e-")}; windows
start at 0 and at the 50 s impact; t_red(A) is the time until √(δ²+θ²) stays below A (docs/design.md#metrics).

**The rig** (`scenarios/rig-harsh.json` = `harsh` + the values below). None of them is measured on
the paper's rig (an INTECO 3-D crane on a Stewart platform); each is an assumption of a plausible
order of magnitude for such a tabletop crane, and the controllers' model keeps none of them (they
are unknown disturbances to every law):

- trolley friction per rail: viscous {rig['plant']['trolley_viscous_friction_Nspm']} N s/m and Coulomb
  {rig['plant']['trolley_coulomb_friction_N']} N ({100 * rig['plant']['trolley_coulomb_friction_N'] / (HARSH['plant']['trolley_mass_kg'] * G):.0f} % of the trolley's weight), tanh-smoothed over
  {rig['plant']['coulomb_smoothing_mps'] * 1000:g} mm/s;
- viscous swing damping {rig['plant']['swing_damping_Nmsprad']} N m s/rad on δ and θ: a free-swing damping
  ratio of {float(rig['plant']['swing_damping_Nmsprad']) * ZETA_PER_CS:.4f} for the {M_P:g} kg payload on the
  {L:g} m rope (amplitude time constant {TAU_TIMES_CS / float(rig['plant']['swing_damping_Nmsprad']):.0f} s);
- encoders: trolley {rig['sensors']['quantization']['x_m'] * 1e6:g} µm per count with
  {rig['sensors']['noise_std']['x_m'] * 1e6:g} µm jitter; swing angles {2 * math.pi / rig['sensors']['quantization']['delta_rad']:.0f} counts per turn
  ({rig['sensors']['quantization']['delta_rad']:g} rad) with {rig['sensors']['noise_std']['delta_rad']:g} rad jitter;
  IMU roll/pitch noise {rig['sensors']['ship_noise_std_rad']:g} rad; every velocity estimated by a
  {rig['sensors']['velocity_filter_hz']:g} Hz low-pass of the backward difference;
- no actuator delay or slew limit (their effect is shown separately below).

### The three laws on rig-harsh against the rigid harsh, and each effect alone

{table(out, [("harsh (rigid)", "rigid"), ("rig-harsh (all)", "rig"),
              ("friction only", "friction-only"), ("swing damping only", "damping-only"),
              ("sensors only", "sensors-only"), ("trolley encoders only", "sensors-trolley"),
              ("angle encoders only", "sensors-angles"), ("IMU noise only", "sensors-ship")])}

### More swing damping (rig-harsh with c_s varied; free-swing ζ = {ZETA_PER_CS:.3f} c_s)

{table(out, [(f"c_s = {cs}", f"damping-{cs}") for cs in DAMPING_SWEEP[1:]])}

### Actuator effects left out of rig-harsh

{table(out, [("harsh (rigid) + 1 sample delay", "rigid-delay-1"),
              ("rig-harsh + 1 sample delay", "rig-delay-1"),
              ("rig-harsh + 1 kN/s slew limit", "rig-rate-1000"),
              ("rig-harsh + 5 kN/s slew limit", "rig-rate-5000"),
              ("rig-harsh + 20 kN/s slew limit", "rig-rate-20000")])}

### The retuned surface (docs/design.md#controllers) on the rigid model and on the rig

{table(out, [("harsh (rigid), retuned", "rigid-retuned"), ("rig-harsh, retuned", "rig-retuned")])}

### What this says

- **Ranking on rig-harsh.** All three laws run. Swing below 10 % of its peak:
  {ranking(out, "rig", "w0.t_red_10pct_s")} s; envelope decay time constant:
  {ranking(out, "rig", "w0.decay_time_constant_s")} s; after the impact, below 0.02 rad:
  {ranking(out, "rig", "w1.t_red_0.02rad_s")} s. Below 0.02 rad within the first window (0–50 s):
  {first_window}. The three are within
  {100 * (t10_rig[1] / t10_rig[0] - 1):.0f} % of each other{proposed_note}; the paper's order
  (proposed ≈ 6 s, SMC ≈ 16 s) does not appear.
- **How much the rig explains.** The assumed rig shortens the swing's decay time constant from
  {range_text(tau_rigid)} s (rigid) to {range_text(tau_rig)} s, a factor of about
  {tau_rigid[0] / tau_rig[1]:.1f}–{tau_rigid[1] / tau_rig[0]:.1f}. Almost all of it is the swing damping
  (alone: {range_text(tau_damping)} s, the same for all three laws); the trolley friction alone gives
  {range_text(tau_friction)} s and the sensors {range_text(tau_sensors)} s.
  From the harsh initial swing of {s0:.3f} rad, 0.02 rad is ln({s0 / 0.02:.1f}) = {math.log(s0 / 0.02):.2f}
  time constants away: the paper's 6 s needs τ ≈ {tau_for_6:.1f} s and its 16 s τ ≈ {tau_for_16:.1f} s,
  i.e. {tau_rigid[0] / tau_for_6:.0f}× and {tau_rigid[0] / tau_for_16:.0f}× faster than the rigid model,
  where the assumed rig gives {tau_rigid[0] / tau_rig[1]:.1f}–{tau_rigid[1] / tau_rig[0]:.1f}×.
- **What damping the paper's numbers would need.** t_red(0.02 rad) ≤ 6 s first happens at
  {cs_text(need6['proposed-asmc'])} for the proposed ASMC and {cs_text(need6['ngo-hong-smc'])} for the SMC;
  ≤ 16 s at {cs_text(need16['proposed-asmc'])} (proposed) and {cs_text(need16['ngo-hong-smc'])} (SMC).
  A free pendulum that dies out within seconds would be obvious on the rig (a free-swing test
  measures c_s directly); the value assumed here, ζ = {cs_rig * ZETA_PER_CS:.4f}, lets it swing with an
  amplitude time constant of {TAU_TIMES_CS / cs_rig:.0f} s. So plausible rig damping explains a factor of
  {decay_factor[0]:.1f}–{decay_factor[1]:.1f} in the decay time constant, not the paper's 6 s or 16 s.
- **It cannot explain the ordering.** Swing damping acts on the plant whatever the law: across the
  sweep, {spread_text}; never
  the 2.7× between the paper's SMC (16 s) and proposed ASMC (6 s).
- **Sensors hurt, mostly through the force.** The swing decay does not change (decay time constant
  {range_text(tau_sensors)} s with the sensors alone), but the SMC's RMS force rises from
  {smc_rms[0]:.1f}, {smc_rms[1]:.1f} N (exact measurement) to {smc_rms[2]:.1f}, {smc_rms[3]:.1f} N (the limit is
  {limit_n:g} N) and the chattering index by {per_law(chatter_ratio)}. One sensor group at a time (SMC, RMS u
  x, y): trolley encoders {group_rms["sensors-trolley"]}, angle encoders {group_rms["sensors-angles"]},
  IMU roll/pitch noise {group_rms["sensors-ship"]} N. The IMU term is the largest: the controllers map
  the inertial target into the crane frame through the measured attitude
  (y_d = (Y_d + h sinφ)/cosφ, docs/design.md#reference), so n_φ = {n_phi:g} rad moves y_d by h n_φ ≈
  {H * n_phi * 1000:.2f} mm (h = {H:g} m), which
  λ1 = ({GAINS["lambda1"][0]:g}, {GAINS["lambda1"][1]:g}) 1/s puts into σ and the SMC's K/Φ = ({GAINS["k_smc_N"][0] / GAINS["boundary_layer"][0]:g}, {GAINS["k_smc_N"][1] / GAINS["boundary_layer"][1]:g}) into the force. A rig that
  filters its attitude, or maps the target with the platform's commanded attitude, avoids it.
- **Actuator dynamics break the paper's ASMCs.** {"; ".join(failures)}. Their switching gain
  K = K* + β(e^‖σ‖ − 1) (max {max_k:.1e} N) makes them bang-bang ±{limit_n:g} N from one sample to the
  next; a drive that cannot reverse within a few samples lets the swing run away{
      ", and on the rigid harsh plant one sample of delay already does" if rigid_delay_fails else ""}.
  A rig running these gains as printed needs a drive that slews {slowest_ok}.
- **A surface designed for the swing survives the rig.** With `retuned` all three laws still bring
  the swing below 0.02 rad within {fmt(retuned[0])}–{fmt(retuned[1])} s on rig-harsh ({retuned_fastest}
  fastest); the rig raises their chattering by {per_law(retuned_chatter)}.

Limits: the rig values are assumptions (each one a single `--set` away from a measured value, e.g.
`--set /plant/swing_damping_Nmsprad=0.01`); the friction is a smoothed Coulomb + viscous law (no
stiction, no Stribeck curve); the ship angles' rates reach the controllers exactly; one noise seed.
"""
    with open(args.out_file, "w") as f:
        f.write(text)
    print(f"wrote {args.out_file}")


if __name__ == "__main__":
    main()
