// shaped-pd: the industrial anti-sway baseline, input shaping. The trolley reference is convolved
// with an input shaper designed for the nominal pendulum (laws/shaped_pd/shaper.hpp: ZV, ZVD, EI)
// and the trolley tracks the shaped reference with a PD loop and a model feedforward, per axis i:
//
//   u_i = w (m_t + m_p)(ä_s,i + g r_i) − kp_i (q_i − a_s,i) − kd_i (q̇_i − ȧ_s,i)
//
//   a_s = Σ_j w_j a(t − n_j T_s)   the shaped reference (position, velocity, acceleration alike)
//   r_i                            the vertical component of rail i's direction on the tilted ship
//                                  (r_x = −sin ψ, r_y = cos ψ sin φ; as
//                                  examples/laws/pd_swing.cpp): (m_t + m_p) g r_i is the weight's
//                                  pull along the rail, measured from the ship's attitude, not from
//                                  the swing
//   w                              the feedforward's weight (1 by default)
//
// There is NO swing feedback: the swing angles are never read. A shaper removes the swing that the
// reference's own motion would excite, on the mode it was designed for; it cannot remove a swing
// that is there at t = 0, nor one an impact or the ship's motion puts in, nor the swing of a rope
// longer or shorter than the nominal one. That is the point of the baseline.
//
// Why a stiff PD loop: the shaper cancels the swing on the mode of the pendulum driven by the
// trolley's acceleration. In closed loop the payload's reaction m_p l δ̈ pushes the trolley back, so
// the loop's swing mode is the pendulum's only while the trolley follows the shaped reference
// closely; linearised (m_t l s⁴ + kd l s³ + (kp l + (m_t + m_p) g) s² + kd g s + kp g), for the
// paper's crane the defaults kp = 400 N/m, kd = 80 N s/m put it at 0.988 ω_n (ZV's residual 3 %,
// ZVD's 0.1 % of the unshaped move), kp = 25 at 1.06 ω_n (ZV's residual 17 %). The trolley poles,
// −19.5 and −7.0 /s, are slow enough for T_s = 10 ms, and on a 0.2 m move the force stays far below
// the 50 N of the `retuned` gain set.
//
// The sampled realisation (shaper.cpp, ShapeSampled): a FIR of at most 8 taps with integer delays,
// exact at the design pole in discrete time. The past reference is kept in a ring buffer of the
// law's memory, kHistory samples (16.4 s at 1 kHz); init refuses a shaper longer than that.
// Before t = 0 the reference is at rest where the field initial_history says: at the reference's
// own position at t = 0, or at the trolley's measured position at t = 0 (the default: then the move
// from where the trolley starts onto the reference is shaped too, as a crane's operator command
// would be).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>

#include "cranebench/law.h"
#include "shaper.hpp"

namespace {

namespace sp = cranebench::shaped_pd;

enum Slot : int {
  kShaper = 0,
  kTolerance = 1,
  kFrequencyScale = 2,
  kKp = 3,
  kKd = 5,
  kFeedforward = 7,
  kInitialHistory = 8,
  kGainCount = 9
};

constexpr double kInf = HUGE_VAL;

const cranebench_field kFields[] = {
    {.key = "shaper",
     .unit = "-",
     .doc = "the input shaper: 0 none (plain PD), 1 ZV, 2 ZVD, 3 EI",
     .shape = CRANEBENCH_SCALAR,
     .tunable = 0,
     .default_value = {2.0, 0.0},
     .minimum = 0.0,
     .maximum = 3.0,
     .minimum_exclusive = 0,
     .maximum_exclusive = 0},
    {.key = "vibration_tolerance",
     .unit = "-",
     .doc = "EI's tolerable residual vibration V at the design frequency (a fraction of the "
            "unshaped one)",
     .shape = CRANEBENCH_SCALAR,
     .tunable = 0,
     .default_value = {0.05, 0.0},
     .minimum = 0.0,
     .maximum = 1.0,
     .minimum_exclusive = 1,
     .maximum_exclusive = 1},
    {.key = "design_frequency_scale",
     .unit = "-",
     .doc = "the shaper's design frequency over the nominal pendulum's √(g/l) (robust-design knob)",
     .shape = CRANEBENCH_SCALAR,
     .tunable = 1,
     .default_value = {1.0, 0.0},
     .minimum = 0.1,
     .maximum = 10.0,
     .minimum_exclusive = 0,
     .maximum_exclusive = 0},
    {.key = "kp_N_per_m",
     .unit = "N/m",
     .doc = "position gain on the error to the shaped reference",
     .shape = CRANEBENCH_PER_AXIS,
     .tunable = 1,
     .default_value = {400.0, 400.0},
     .minimum = 0.0,
     .maximum = kInf,
     .minimum_exclusive = 0,
     .maximum_exclusive = 0},
    {.key = "kd_Ns_per_m",
     .unit = "N s/m",
     .doc = "rate gain on the error to the shaped reference; must be > 0 where kp_N_per_m > 0",
     .shape = CRANEBENCH_PER_AXIS,
     .tunable = 1,
     .default_value = {80.0, 80.0},
     .minimum = 0.0,
     .maximum = kInf,
     .minimum_exclusive = 0,
     .maximum_exclusive = 0},
    {.key = "feedforward",
     .unit = "-",
     .doc = "weight of the feedforward (m_t + m_p)(shaped reference acceleration + g · the rail's "
            "tilt) on the nominal crane",
     .shape = CRANEBENCH_SCALAR,
     .tunable = 0,
     .default_value = {1.0, 0.0},
     .minimum = 0.0,
     .maximum = 1.0,
     .minimum_exclusive = 0,
     .maximum_exclusive = 0},
    {.key = "initial_history",
     .unit = "-",
     .doc = "the reference before t = 0, at rest: 0 at the reference's position at t = 0, 1 at "
            "the trolley's measured position at t = 0 (the initial offset is shaped too)",
     .shape = CRANEBENCH_SCALAR,
     .tunable = 0,
     .default_value = {1.0, 0.0},
     .minimum = 0.0,
     .maximum = 1.0,
     .minimum_exclusive = 0,
     .maximum_exclusive = 0},
};

constexpr uint32_t kShaperColumns = 2 * sp::kMaxImpulses;
constexpr uint32_t kTapColumns = 2 * sp::kMaxTaps;

const cranebench_signal kSignals[] = {
    {"shaped_reference", "m", "the shaped trolley position reference (x, y)", 2},
    {"shaper", "-, s",
     "the design: impulse amplitudes A_1..A_4 then times t_1..t_4 [s] (zero past the last)",
     kShaperColumns},
    {"shaper_taps", "-, samples",
     "the sampled filter applied: weights w_1..w_8 then delays n_1..n_8 [samples]", kTapColumns},
};
constexpr int kShapedReferenceColumn = 0;
constexpr int kShaperColumn = 2;
constexpr int kTapColumn = kShaperColumn + static_cast<int>(kShaperColumns);

// The reference's past: 16384 samples of (position, velocity, acceleration) per axis, 768 KiB.
constexpr int kHistory = 1 << 14;
constexpr int kHistoryMask = kHistory - 1;

struct ReferenceSample {
  double value[2][3];  // [axis][position, velocity, acceleration]
};

struct Memory {
  double total_mass_kg;  // m_t + m_p, nominal
  double gravity_mps2;
  sp::ImpulseSequence design;
  sp::SampledShaper sampled;
  int64_t samples;             // steps so far: the next sample's index k
  double initial_position[2];  // the reference before t = 0 (at rest)
  ReferenceSample history[kHistory];
};
static_assert(sizeof(Memory) <= (std::size_t{1} << 20), "a law's memory is at most 1 MiB");

void Message(char* message, std::size_t size, const char* text) noexcept {
  if (size > 0) std::snprintf(message, size, "%s", text);
}

int Init(const cranebench_init_args* args, void* raw_memory, char* message,
         std::size_t message_size) noexcept {
  if (args->gain_count != kGainCount) {
    Message(message, message_size, "shaped-pd: the host passed the wrong number of gains");
    return CRANEBENCH_FAILED;
  }
  const double* gains = args->gains;
  const double kind_value = gains[kShaper];
  if (kind_value != std::floor(kind_value)) {
    if (message_size > 0) {
      std::snprintf(message, message_size,
                    "shaper: must be an integer (0 none, 1 ZV, 2 ZVD, 3 EI), got %.17g",
                    kind_value);
    }
    return CRANEBENCH_FAILED;
  }
  if (gains[kInitialHistory] != 0.0 && gains[kInitialHistory] != 1.0) {
    if (message_size > 0) {
      std::snprintf(message, message_size,
                    "initial_history: must be 0 (the reference at t = 0) or 1 (the trolley at "
                    "t = 0), got %.17g",
                    gains[kInitialHistory]);
    }
    return CRANEBENCH_FAILED;
  }
  for (int i = 0; i < 2; ++i) {
    // Without damping the trolley's position loop (m_t + m_p) s² + kp is an undamped oscillator,
    // and nothing here damps it: the law has no swing term.
    if (gains[kKp + i] > 0.0 && gains[kKd + i] == 0.0) {
      if (message_size > 0) {
        std::snprintf(message, message_size,
                      "kd_Ns_per_m/%d: must be > 0 when kp_N_per_m/%d > 0 (else the trolley "
                      "oscillates undamped), got 0",
                      i, i);
      }
      return CRANEBENCH_FAILED;
    }
  }
  const cranebench_crane& crane = args->nominal;
  const sp::ShaperKind kind = static_cast<sp::ShaperKind>(static_cast<int>(kind_value));
  sp::Mode mode = sp::PendulumMode(crane.gravity_mps2, crane.rope_length_m, crane.payload_mass_kg,
                                   crane.swing_damping_Nmsprad);
  mode.natural_frequency_radps *= gains[kFrequencyScale];
  if (kind == sp::ShaperKind::kEi && mode.damping_ratio > 0.0 &&
      gains[kTolerance] > sp::kEiFitMaxTolerance) {
    if (message_size > 0) {
      std::snprintf(message, message_size,
                    "vibration_tolerance: EI for a damped swing (ζ = %.6g from the nominal "
                    "swing_damping_Nmsprad) is a curve fit, accepted for V ≤ %.6g, got %.6g",
                    mode.damping_ratio, sp::kEiFitMaxTolerance, gains[kTolerance]);
    }
    return CRANEBENCH_FAILED;
  }
  Memory* memory = static_cast<Memory*>(raw_memory);
  const char* why = nullptr;
  if (!sp::DesignShaper(kind, mode, gains[kTolerance], &memory->design, &why)) {
    if (message_size > 0) {
      std::snprintf(message, message_size,
                    "shaper: %s (nominal rope_length_m %.6g, swing_damping_Nmsprad %.6g: ω = "
                    "%.6g rad/s, ζ = %.6g; vibration_tolerance %.6g)",
                    why, crane.rope_length_m, crane.swing_damping_Nmsprad,
                    mode.natural_frequency_radps, mode.damping_ratio, gains[kTolerance]);
    }
    return CRANEBENCH_FAILED;
  }
  if (!sp::ShapeSampled(memory->design, kind, mode, args->sample_period_s, &memory->sampled,
                        &why)) {
    if (message_size > 0) {
      std::snprintf(message, message_size,
                    "design_frequency_scale: %s (ω = %.6g rad/s, T_s = %.6g s)", why,
                    mode.natural_frequency_radps, args->sample_period_s);
    }
    return CRANEBENCH_FAILED;
  }
  const int longest = memory->sampled.delay[memory->sampled.count - 1];
  if (longest >= kHistory) {
    if (message_size > 0) {
      std::snprintf(message, message_size,
                    "shaper: the shaper lasts %.6g s (%d samples of %.6g s), longer than the "
                    "law's reference history of %d samples (nominal rope_length_m %.6g, "
                    "design_frequency_scale %.6g)",
                    memory->design.time_s[memory->design.count - 1], longest, args->sample_period_s,
                    kHistory - 1, crane.rope_length_m, gains[kFrequencyScale]);
    }
    return CRANEBENCH_FAILED;
  }
  memory->total_mass_kg = crane.trolley_mass_kg + crane.payload_mass_kg;
  memory->gravity_mps2 = crane.gravity_mps2;
  memory->samples = 0;
  return CRANEBENCH_OK;
}

int Step(void* raw_memory, const double* gains, const cranebench_measurement* m,
         const cranebench_reference* ref, cranebench_output* out) noexcept {
  Memory* memory = static_cast<Memory*>(raw_memory);
  const int64_t k = memory->samples;
  if (k == 0) {
    for (int i = 0; i < 2; ++i) {
      memory->initial_position[i] = gains[kInitialHistory] == 1.0 ? m->q[i] : ref->position_m[i];
    }
  }
  ReferenceSample& now = memory->history[k & kHistoryMask];
  for (int i = 0; i < 2; ++i) {
    now.value[i][0] = ref->position_m[i];
    now.value[i][1] = ref->velocity_mps[i];
    now.value[i][2] = ref->acceleration_mps2[i];
  }
  // The shaped reference Σ_j w_j r_{k − n_j}; before t = 0 the reference rests at the initial
  // position.
  double shaped[2][3] = {};
  const sp::SampledShaper& filter = memory->sampled;
  for (int j = 0; j < filter.count; ++j) {
    const double w = filter.weight[j];
    if (filter.delay[j] > k) {
      for (int i = 0; i < 2; ++i) shaped[i][0] += w * memory->initial_position[i];
      continue;
    }
    const ReferenceSample& past = memory->history[(k - filter.delay[j]) & kHistoryMask];
    for (int i = 0; i < 2; ++i) {
      for (int d = 0; d < 3; ++d) shaped[i][d] += w * past.value[i][d];
    }
  }
  memory->samples = k + 1;

  const cranebench_ship& ship = m->ship;
  const double rail_tilt[2] = {-std::sin(ship.pitch_rad),
                               std::cos(ship.pitch_rad) * std::sin(ship.roll_rad)};
  for (int i = 0; i < 2; ++i) {
    const double feedforward = gains[kFeedforward] * memory->total_mass_kg *
                               (shaped[i][2] + memory->gravity_mps2 * rail_tilt[i]);
    out->force_N[i] = feedforward - gains[kKp + i] * (m->q[i] - shaped[i][0]) -
                      gains[kKd + i] * (m->qd[i] - shaped[i][1]);
    out->signals[kShapedReferenceColumn + i] = shaped[i][0];
  }
  // The design, constant over the run (written every step: the host keeps the signal values, but
  // every sample is then self-contained).
  const sp::ImpulseSequence& design = memory->design;
  for (int i = 0; i < sp::kMaxImpulses; ++i) {
    out->signals[kShaperColumn + i] = design.amplitude[i];
    out->signals[kShaperColumn + sp::kMaxImpulses + i] = design.time_s[i];
  }
  for (int j = 0; j < sp::kMaxTaps; ++j) {
    const bool used = j < filter.count;
    out->signals[kTapColumn + j] = used ? filter.weight[j] : 0.0;
    out->signals[kTapColumn + sp::kMaxTaps + j] = used ? filter.delay[j] : 0.0;
  }
  return CRANEBENCH_OK;
}

const cranebench_law kLaw = {
    CRANEBENCH_LAW_SIZES,
    "shaped-pd",
    "input shaping (ZV, ZVD, EI on the nominal pendulum) of the trolley reference tracked by PD, "
    "no swing feedback (the industrial baseline)",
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
