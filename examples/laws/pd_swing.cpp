// pd-swing: PID trolley control with swing-rate feedback, a law written against cranebench/law.h
// alone (docs/writing-a-law.md explains it line by line). Per axis i (x, y):
//
//   u_i = w (m_t + m_p)(q̈_d,i + g r_i) − kp_i e_i − kd_i ė_i − ki_i ∫e_i dt + ks_i v_i
//
//   e_i = q_i − q_d,i    the trolley's tracking error, ė_i its rate
//   r_i                  the vertical component of the rail's direction on the tilted ship:
//                        r_x = −sin ψ, r_y = cos ψ sin φ (the first two columns of R = R_y(ψ)R_x(φ)
//                        of (2)); (m_t + m_p) g r_i is the weight's pull along the rail
//   v_i                  the swing rate as the payload's velocity relative to the trolley over l:
//                        the payload hangs at x − l sin δ cos θ, y + l sin θ, so v_x = −δ̇, v_y = +θ̇
//   w                    the weight of the feedforward (1 by default), on the nominal crane
//
// Why the swing term damps the swing: linearised about the hanging payload with the ship still,
// the swing equation of the model (M q̈ + n = [u; 0], plant/) is l δ̈ + g δ = ẍ for x and
// l θ̈ + g θ = −ÿ for y. The pendulum's energy E = ½ m_p l² δ̇² + ½ m_p g l δ² then changes at
// Ė = m_p l δ̇ ẍ (x) and Ė = −m_p l θ̇ ÿ (y): accelerating the trolley along v (after the payload)
// drains it. With the defaults (kp = 10 N/m, kd = 10 N s/m, ks = 5 N s/rad, ki = 2 N/(m s), the
// paper's crane: 3 kg, 0.73 kg, 0.32 m) the linearised channel's slowest swing pole is at −2.0 /s
// against the undamped ±5.5 i rad/s of the bare pendulum; on c3-initial-swing (0.25 and −0.45 rad
// at t = 0, 50 N limit) the swing is below 0.02 rad within 2 s and at the 0.002 rad the ship's
// motion keeps up from 3 s, the trolley within 2 cm of the circle (tests/laws/test_pd_swing.cpp).
//
// C++20 (its designated initializers name the members of the header's structs) behind a C entry:
// every function the host calls is noexcept, so an exception (there is none here: no allocation, no
// throwing call) would end the process with std::terminate rather than unwind through the host's C
// frames.
#include <cmath>
#include <cstdio>

#include "cranebench/law.h"

namespace {

// The gain slots in the order of kFields (a per-axis field takes two: x, y).
enum Slot : int { kKp = 0, kKd = 2, kKi = 4, kKs = 6, kFeedforward = 8, kGainCount = 9 };

constexpr double kInf = HUGE_VAL;

const cranebench_field kFields[] = {
    {.key = "kp_N_per_m",
     .unit = "N/m",
     .doc = "position gain on the trolley's tracking error e = q_a − q_a,d",
     .shape = CRANEBENCH_PER_AXIS,
     .tunable = 1,
     .default_value = {10.0, 10.0},
     .minimum = 0.0,
     .maximum = kInf,
     .minimum_exclusive = 0,
     .maximum_exclusive = 0},
    {.key = "kd_Ns_per_m",
     .unit = "N s/m",
     .doc = "rate gain on ė; must be > 0 where kp_N_per_m > 0",
     .shape = CRANEBENCH_PER_AXIS,
     .tunable = 1,
     .default_value = {10.0, 10.0},
     .minimum = 0.0,
     .maximum = kInf,
     .minimum_exclusive = 0,
     .maximum_exclusive = 0},
    {.key = "ki_N_per_ms",
     .unit = "N/(m s)",
     .doc = "integral gain on ∫e dt (held while the force exceeds the actuator's limit); below "
            "kp·kd/(m_t + m_p)",
     .shape = CRANEBENCH_PER_AXIS,
     .tunable = 1,
     .default_value = {2.0, 2.0},
     .minimum = 0.0,
     .maximum = kInf,
     .minimum_exclusive = 0,
     .maximum_exclusive = 0},
    {.key = "ks_Ns_per_rad",
     .unit = "N s/rad",
     .doc = "swing-rate gain: the trolley follows the payload's swing (x: −ks δ̇, y: +ks θ̇)",
     .shape = CRANEBENCH_PER_AXIS,
     .tunable = 1,
     .default_value = {5.0, 5.0},
     .minimum = 0.0,
     .maximum = kInf,
     .minimum_exclusive = 0,
     .maximum_exclusive = 0},
    {.key = "feedforward",
     .unit = "-",
     .doc =
         "weight of the feedforward (m_t + m_p)(q̈_a,d + g · the rail's tilt) on the nominal crane",
     .shape = CRANEBENCH_SCALAR,
     .tunable = 0,
     .default_value = {1.0, 0.0},
     .minimum = 0.0,
     .maximum = 1.0,
     .minimum_exclusive = 0,
     .maximum_exclusive = 0},
};

const cranebench_signal kSignals[] = {
    {"swing_term", "N", "ks_i v_i: the swing feedback's share of the force, per axis", 2},
    {"feedforward", "N", "the model feedforward's share of the force, per axis", 2},
};

// Per run. init fills the constants from the nominal crane and T_s; step advances the integral.
struct Memory {
  double total_mass_kg;  // m_t + m_p, nominal
  double gravity_mps2;
  double sample_period_s;
  double force_limit_N;
  double error_integral_ms[2];  // ∫e dt up to the previous sample (explicit Euler)
};

void Message(char* message, std::size_t size, const char* text) noexcept {
  if (size > 0) std::snprintf(message, size, "%s", text);
}

int Init(const cranebench_init_args* args, void* raw_memory, char* message,
         std::size_t message_size) noexcept {
  if (args->gain_count != kGainCount) {
    Message(message, message_size, "pd-swing: the host passed the wrong number of gains");
    return CRANEBENCH_FAILED;
  }
  const double* gains = args->gains;
  const double total_mass = args->nominal.trolley_mass_kg + args->nominal.payload_mass_kg;
  for (int i = 0; i < 2; ++i) {
    const double kp = gains[kKp + i], kd = gains[kKd + i], ki = gains[kKi + i];
    // Without damping the trolley's position loop m s² + kp is an undamped oscillator (the swing
    // term damps the swing, not the trolley).
    if (kp > 0.0 && kd == 0.0) {
      if (message_size > 0) {
        std::snprintf(message, message_size,
                      "kd_Ns_per_m/%d: must be > 0 when kp_N_per_m/%d > 0 (else the trolley "
                      "oscillates undamped), got 0",
                      i, i);
      }
      return CRANEBENCH_FAILED;
    }
    // Routh–Hurwitz for the trolley loop with the integral, m s³ + kd s² + kp s + ki on the
    // nominal mass (the payload lumped in): stable only for ki < kp kd / m.
    const double ki_max = kp * kd / total_mass;
    if (ki > 0.0 && !(ki < ki_max)) {
      if (message_size > 0) {
        std::snprintf(message, message_size,
                      "ki_N_per_ms/%d: must be < kp·kd/(m_t + m_p) = %.6g for the nominal crane "
                      "(Routh–Hurwitz of the trolley loop), got %.6g",
                      i, ki_max, ki);
      }
      return CRANEBENCH_FAILED;
    }
  }
  Memory* memory = static_cast<Memory*>(raw_memory);
  memory->total_mass_kg = total_mass;
  memory->gravity_mps2 = args->nominal.gravity_mps2;
  memory->sample_period_s = args->sample_period_s;
  memory->force_limit_N = args->force_limit_N;
  memory->error_integral_ms[0] = memory->error_integral_ms[1] = 0.0;
  return CRANEBENCH_OK;
}

int Step(void* raw_memory, const double* gains, const cranebench_measurement* m,
         const cranebench_reference* ref, cranebench_output* out) noexcept {
  Memory* memory = static_cast<Memory*>(raw_memory);
  const cranebench_ship& ship = m->ship;
  // The vertical components of the rails' directions R e_1, R e_2.
  const double rail_tilt[2] = {-std::sin(ship.pitch_rad),
                               std::cos(ship.pitch_rad) * std::sin(ship.roll_rad)};
  // The payload's velocity relative to the trolley, over l, along each rail.
  const double swing_rate[2] = {-m->qd[2], m->qd[3]};
  for (int i = 0; i < 2; ++i) {
    const double e = m->q[i] - ref->position_m[i];
    const double ed = m->qd[i] - ref->velocity_mps[i];
    const double feedforward = gains[kFeedforward] * memory->total_mass_kg *
                               (ref->acceleration_mps2[i] + memory->gravity_mps2 * rail_tilt[i]);
    const double swing = gains[kKs + i] * swing_rate[i];
    const double u = feedforward - gains[kKp + i] * e - gains[kKd + i] * ed -
                     gains[kKi + i] * memory->error_integral_ms[i] + swing;
    out->force_N[i] = u;
    out->signals[i] = swing;
    out->signals[2 + i] = feedforward;
    // Conditional integration: while the actuator clips the force, the integral would only wind
    // up.
    if (!(std::fabs(u) > memory->force_limit_N)) {
      memory->error_integral_ms[i] += memory->sample_period_s * e;
    }
  }
  return CRANEBENCH_OK;
}

const cranebench_law kLaw = {
    CRANEBENCH_LAW_SIZES,
    "pd-swing",
    "PID trolley control with swing-rate feedback and a model feedforward (an example law)",
    kFields,
    sizeof kFields / sizeof kFields[0],
    kSignals,
    sizeof kSignals / sizeof kSignals[0],
    sizeof(Memory),
    Init,
    Step,
};

}  // namespace

extern "C" CRANEBENCH_LAW_EXPORT const cranebench_law* cranebench_law_v1(void) {
  return &kLaw;
}
