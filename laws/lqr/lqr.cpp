// lqr: discrete-time LQR state feedback on the crane's two linearised swing channels, the
// industrial baseline of the fair comparison, written against cranebench/law.h alone. Per axis
// i (channel c: x–δ with s_c = +1, y–θ with s_c = −1; a the trolley coordinate, u the swing angle):
//
//   F_i = F_ff,i − K_i x̃_i,   x̃_i = [a − a_d, u − u_d, ȧ − ȧ_d, u̇, z]
//   z    = T_s Σ (a − a_d)                 the integral of the trolley error (integral action)
//   u_d  = s_c p̈_c/(g + p̈_Z)              the swing the reference's acceleration hangs the payload
//   at F_ff = (m_t + m_p) R e_i · (p̈ + g e_Z) + b ȧ_d
//
// K_i is the LQR gain of the channel linearised about the hanging payload (ship still), sampled
// exactly for the zero-order hold at T_s, for the cost Σ x̃ᵀ diag(q) x̃ + r F² (lqr_design.hpp: the
// linearisation with the nominal's viscous friction b and swing damping d, the discretisation,
// the Riccati equation's doubling solver and its checks). init designs both channels from the
// nominal crane and T_s; weights without a stabilising gain (a zero position weight without
// integral action) are refused with the field's key first.
//
// The feedforward. p̈ is the inertial acceleration of the reference point c = [a_d,x, a_d,y, h]
// of the crane frame, p̈ = R c̈ + 2 Ṙ ċ + R̈ c + z̈ e_Z with R = R_y(ψ) R_x(φ) of the measured
// attitude (its rates and accelerations measured too), p̈_c its inertial X (x–δ) or Y (y–θ)
// component. The swing angles are measured against the inertial vertical, and the payload's
// pendulum is driven by the inertial acceleration of its suspension point: hanging still under a
// trolley that accelerates with p̈, the rope lies along g e_Z + p̈, i.e. δ = p̈_X/(g + p̈_Z),
// θ = −p̈_Y/(g + p̈_Z) to first order, and moving trolley and payload so takes the force
// (m_t + m_p)(p̈ + g e_Z) along the rail R e_i (the weight's pull along the tilted rail included:
// R e_i · g e_Z = g r_i, r_x = −sin ψ, r_y = cos ψ sin φ, as pd-swing). With the ship still this
// is u_d = s_c ä_d/g and F_ff = (m_t + m_p) ä_d: under a constant acceleration A the linearised
// channel holds still relative to the trolley at u = s_c A/g (l ü = s_c ä − g u = 0) with
// F = (m_t + m_p) A, so the error x̃ obeys the linear model the gain was designed for. On the
// moving ship the crane-frame ä_d is no such acceleration: to hold the inertial circle the
// trolley moves along its rails with the ship's roll and pitch (h sin φ: ±3 cm at 0.125 Hz on
// c1-waves, ä_d ≈ 0.02 m/s²) while its suspension point stays on the circle, and u_d = s_c ä_d/g
// would ask the payload for a swing of ~2 mrad that nothing makes: the law then fights its own
// feedforward (on c1-waves 2.7 mm of RMS tracking error after 5 s against 3 µm with p̈). b ȧ_d is
// the nominal's viscous friction at the reference's velocity. The nominal's Coulomb friction and
// the payload's actual swing in the load are left to the feedback (and to the integral).
//
// Anti-windup by conditional integration. The integral's increment T_s (a − a_d) changes the next
// command by −K_z T_s (a − a_d); while the command already exceeds the force limit in that
// direction (the trolley pushed back at the limit against its error) the increment is dropped, so
// the integral does not wind up behind a saturated actuator; it integrates again as soon as the
// command is inside the limit or the increment would bring it back. (With K_z > 0, as every
// design here has: no integration while F > F_max and a < a_d, or F < −F_max and a > a_d.)
//
// Memory: the gains K (per axis, 5 columns, the 5th 0 without integral action), the integrals
// and the constants step needs. No heap anywhere: the design uses fixed-size Eigen matrices on the
// stack. Every entry point is noexcept (nothing here throws).
#include <Eigen/Core>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "cranebench/law.h"
#include "lqr_design.hpp"

namespace {

namespace lqr = cranebench::lqr;

// The gain slots in the order of kFields (each field per axis: x, y).
enum Slot : int {
  kPosition = 0,
  kAngle = 2,
  kVelocity = 4,
  kAngleRate = 6,
  kIntegral = 8,
  kInput = 10,
  kGainCount = 12
};

constexpr double kInf = HUGE_VAL;

// Bryson's rule for the defaults: 10 cm of trolley error, 0.1 rad of swing, 1 m/s, 1 rad/s and
// 31.6 N of force weigh the same (q = 1/x_max², r = 1/F_max²); no integral action.
const cranebench_field kFields[] = {
    {.key = lqr::kPositionKey,
     .unit = "1/m^2",
     .doc = "Q weight on the trolley error a − a_d; > 0 unless q_integral_per_m2s2 > 0",
     .shape = CRANEBENCH_PER_AXIS,
     .tunable = 1,
     .default_value = {100.0, 100.0},
     .minimum = 0.0,
     .maximum = kInf,
     .minimum_exclusive = 0,
     .maximum_exclusive = 0},
    {.key = lqr::kAngleKey,
     .unit = "1/rad^2",
     .doc = "Q weight on the swing angle's error u − u_d (x: δ, y: θ; u_d the angle the "
            "reference's inertial acceleration hangs the payload at)",
     .shape = CRANEBENCH_PER_AXIS,
     .tunable = 1,
     .default_value = {100.0, 100.0},
     .minimum = 0.0,
     .maximum = kInf,
     .minimum_exclusive = 0,
     .maximum_exclusive = 0},
    {.key = lqr::kVelocityKey,
     .unit = "s^2/m^2",
     .doc = "Q weight on the trolley's velocity error ȧ − ȧ_d",
     .shape = CRANEBENCH_PER_AXIS,
     .tunable = 1,
     .default_value = {1.0, 1.0},
     .minimum = 0.0,
     .maximum = kInf,
     .minimum_exclusive = 0,
     .maximum_exclusive = 0},
    {.key = lqr::kAngleRateKey,
     .unit = "s^2/rad^2",
     .doc = "Q weight on the swing rate u̇",
     .shape = CRANEBENCH_PER_AXIS,
     .tunable = 1,
     .default_value = {1.0, 1.0},
     .minimum = 0.0,
     .maximum = kInf,
     .minimum_exclusive = 0,
     .maximum_exclusive = 0},
    {.key = lqr::kIntegralKey,
     .unit = "1/(m^2 s^2)",
     .doc = "Q weight on the integral of the trolley error; 0: no integral action (4 states)",
     .shape = CRANEBENCH_PER_AXIS,
     .tunable = 1,
     .default_value = {0.0, 0.0},
     .minimum = 0.0,
     .maximum = kInf,
     .minimum_exclusive = 0,
     .maximum_exclusive = 0},
    {.key = lqr::kInputKey,
     .unit = "1/N^2",
     .doc = "R weight on the force F",
     .shape = CRANEBENCH_PER_AXIS,
     .tunable = 1,
     .default_value = {1e-3, 1e-3},
     .minimum = 0.0,
     .maximum = kInf,
     .minimum_exclusive = 1,
     .maximum_exclusive = 0},
};

constexpr int kColumns = 5;

const cranebench_signal kSignals[] = {
    {"gain_x", "-",
     "K of x–δ over [x − x_d (N/m), δ − δ_d (N/rad), ẋ − ẋ_d (N s/m), δ̇ (N s/rad), z (N/(m s))]",
     kColumns},
    {"gain_y", "-",
     "K of y–θ over [y − y_d (N/m), θ − θ_d (N/rad), ẏ − ẏ_d (N s/m), θ̇ (N s/rad), z (N/(m s))]",
     kColumns},
    {"integral", "m s", "z: the integral of the trolley error per axis, as used at the sample", 2},
};

// Per run: the gains init designed and the integrals step advances.
struct Memory {
  double gain[2][kColumns];  // K per axis; the 5th column 0 without integral action
  double integral_ms[2];     // z per axis, up to the previous sample
  bool integral_action[2];
  double total_mass_kg;  // m_t + m_p, nominal
  double gravity_mps2;
  double crane_height_m;
  double viscous_friction_Nspm;  // b, nominal
  double sample_period_s;
  double force_limit_N;
};

void Message(char* message, std::size_t size, const char* text) noexcept {
  if (size > 0) std::snprintf(message, size, "%s", text);
}

// The design's refusal of axis i with its leading keys named per axis, the way cranebench names a
// per-axis value: "q_position_per_m2: ..." becomes "q_position_per_m2/1: ...", and every key of a
// list "q_position_per_m2, ..., r_per_N2: ..." alike.
void AxisMessage(const char* reason, int axis, char* message, std::size_t size) noexcept {
  if (size == 0) return;
  const char* end = std::strchr(reason, ':');
  if (end == nullptr) {
    Message(message, size, reason);
    return;
  }
  std::size_t used = 0;
  auto append = [&](const char* text, std::size_t length) {
    for (std::size_t j = 0; j < length && used + 1 < size; ++j) message[used++] = text[j];
    message[used] = '\0';
  };
  const char axis_text[3] = {'/', static_cast<char>('0' + axis), '\0'};
  const char* key = reason;
  while (key < end) {
    const char* comma = std::strchr(key, ',');
    const char* key_end = comma != nullptr && comma < end ? comma : end;
    append(key, static_cast<std::size_t>(key_end - key));
    append(axis_text, 2);
    if (key_end == end) break;
    append(", ", 2);
    key = key_end + 1;
    while (*key == ' ') ++key;
  }
  append(end, std::strlen(end));
}

int Init(const cranebench_init_args* args, void* raw_memory, char* message,
         std::size_t message_size) noexcept {
  if (args->gain_count != kGainCount) {
    Message(message, message_size, "lqr: the host passed the wrong number of gains");
    return CRANEBENCH_FAILED;
  }
  const double* gains = args->gains;
  const cranebench_crane& nominal = args->nominal;
  const lqr::NominalCrane crane{
      .trolley_mass_kg = nominal.trolley_mass_kg,
      .payload_mass_kg = nominal.payload_mass_kg,
      .rope_length_m = nominal.rope_length_m,
      .gravity_mps2 = nominal.gravity_mps2,
      .trolley_viscous_friction_Nspm = nominal.trolley_viscous_friction_Nspm,
      .swing_damping_Nmsprad = nominal.swing_damping_Nmsprad};
  // The crane and T_s are the host's (checked by it); their refusal is not a field's.
  if (!lqr::CheckNominal(crane, message, message_size)) return CRANEBENCH_FAILED;
  if (!(args->sample_period_s > 0.0) || !std::isfinite(args->sample_period_s)) {
    Message(message, message_size, "lqr: the sample period must be finite and > 0");
    return CRANEBENCH_FAILED;
  }
  Memory* memory = static_cast<Memory*>(raw_memory);
  for (int i = 0; i < 2; ++i) {
    const lqr::Weights weights{.integral_action = gains[kIntegral + i] > 0.0,
                               .position = gains[kPosition + i],
                               .angle = gains[kAngle + i],
                               .velocity = gains[kVelocity + i],
                               .angle_rate = gains[kAngleRate + i],
                               .integral = gains[kIntegral + i],
                               .input = gains[kInput + i]};
    lqr::ChannelDesign design;
    char reason[256] = "";
    const lqr::Channel channel = i == 0 ? lqr::Channel::kXDelta : lqr::Channel::kYTheta;
    if (!lqr::DesignChannel(crane, channel, args->sample_period_s, weights, &design, reason,
                            sizeof reason)) {
      // The keys first, as the host turns the refusal into `<file>:<pointer>: <reason>`.
      AxisMessage(reason, i, message, message_size);
      return CRANEBENCH_FAILED;
    }
    for (int j = 0; j < kColumns; ++j) memory->gain[i][j] = design.riccati.k(j);
    memory->integral_ms[i] = 0.0;
    memory->integral_action[i] = weights.integral_action;
  }
  memory->total_mass_kg = nominal.trolley_mass_kg + nominal.payload_mass_kg;
  memory->gravity_mps2 = nominal.gravity_mps2;
  memory->crane_height_m = nominal.crane_height_m;
  memory->viscous_friction_Nspm = nominal.trolley_viscous_friction_Nspm;
  memory->sample_period_s = args->sample_period_s;
  memory->force_limit_N = args->force_limit_N;
  return CRANEBENCH_OK;
}

// The inertial acceleration of the reference point, p̈ = R c̈ + 2 Ṙ ċ + R̈ c + z̈ e_Z for
// c = [x_d, y_d, h] in the crane frame and R = R_y(ψ) R_x(φ) of the measured attitude (with
// Ṙ = ψ̇ R_y' R_x + φ̇ R_y R_x', R̈ = ψ̇² R_y'' R_x + ψ̈ R_y' R_x + 2 ψ̇ φ̇ R_y' R_x' + φ̇² R_y R_x'' +
// φ̈ R_y R_x', as plant/crane_model.cpp), and the rails' directions R e_1, R e_2.
struct ReferenceMotion {
  Eigen::Vector3d acceleration;
  Eigen::Vector3d rail[2];
};

ReferenceMotion InertialMotion(const cranebench_ship& ship, const cranebench_reference& ref,
                               double crane_height_m) noexcept {
  const double cr = std::cos(ship.roll_rad), sr = std::sin(ship.roll_rad);
  const double cp = std::cos(ship.pitch_rad), sp = std::sin(ship.pitch_rad);
  Eigen::Matrix3d rx, rx1, rx2, ry, ry1, ry2;
  rx << 1, 0, 0, 0, cr, -sr, 0, sr, cr;
  rx1 << 0, 0, 0, 0, -sr, -cr, 0, cr, -sr;
  rx2 << 0, 0, 0, 0, -cr, sr, 0, -sr, -cr;
  ry << cp, 0, sp, 0, 1, 0, -sp, 0, cp;
  ry1 << -sp, 0, cp, 0, 0, 0, -cp, 0, -sp;
  ry2 << -cp, 0, -sp, 0, 0, 0, sp, 0, -cp;
  const double wr = ship.roll_rate_radps, wp = ship.pitch_rate_radps;
  const Eigen::Matrix3d r = ry * rx;
  const Eigen::Matrix3d r1 = wp * ry1 * rx + wr * ry * rx1;
  const Eigen::Matrix3d r2 = (wp * wp) * ry2 * rx + ship.pitch_acc_radps2 * ry1 * rx +
                             (2.0 * wp * wr) * ry1 * rx1 + (wr * wr) * ry * rx2 +
                             ship.roll_acc_radps2 * ry * rx1;
  const Eigen::Vector3d c(ref.position_m[0], ref.position_m[1], crane_height_m);
  const Eigen::Vector3d cd(ref.velocity_mps[0], ref.velocity_mps[1], 0.0);
  const Eigen::Vector3d cdd(ref.acceleration_mps2[0], ref.acceleration_mps2[1], 0.0);
  ReferenceMotion out;
  out.acceleration = r * cdd + 2.0 * (r1 * cd) + r2 * c;
  out.acceleration.z() += ship.heave_acc_mps2;
  out.rail[0] = r.col(0);
  out.rail[1] = r.col(1);
  return out;
}

int Step(void* raw_memory, const double* /*gains*/, const cranebench_measurement* m,
         const cranebench_reference* ref, cranebench_output* out) noexcept {
  Memory* memory = static_cast<Memory*>(raw_memory);
  const ReferenceMotion motion = InertialMotion(m->ship, *ref, memory->crane_height_m);
  const double g = memory->gravity_mps2;
  // What the payload and the trolley need at the reference: gravity plus the acceleration.
  const Eigen::Vector3d load(motion.acceleration.x(), motion.acceleration.y(),
                             motion.acceleration.z() + g);
  double* signals = out->signals;
  for (int i = 0; i < 2; ++i) {
    const double s = i == 0 ? 1.0 : -1.0;
    const double* k = memory->gain[i];
    // The payload hangs against the load: δ = p̈_X/(g + p̈_Z), θ = −p̈_Y/(g + p̈_Z).
    const double swing = s * load(i) / load.z();
    const double error[kColumns] = {m->q[i] - ref->position_m[i], m->q[2 + i] - swing,
                                    m->qd[i] - ref->velocity_mps[i], m->qd[2 + i],
                                    memory->integral_ms[i]};
    const double feedforward = memory->total_mass_kg * motion.rail[i].dot(load) +
                               memory->viscous_friction_Nspm * ref->velocity_mps[i];
    double feedback = 0.0;
    for (int j = 0; j < kColumns; ++j) feedback += k[j] * error[j];
    const double force = feedforward - feedback;
    out->force_N[i] = force;
    for (int j = 0; j < kColumns; ++j) signals[kColumns * i + j] = k[j];
    signals[2 * kColumns + i] = memory->integral_ms[i];
    if (memory->integral_action[i]) {
      // Conditional integration (the header): drop the increment that would push a command
      // already beyond the limit further out.
      const double increment = memory->sample_period_s * error[0];
      const double push = -k[4] * increment;
      const double limit = memory->force_limit_N;
      const bool winding = (force > limit && push > 0.0) || (force < -limit && push < 0.0);
      if (!winding) memory->integral_ms[i] += increment;
    }
  }
  return CRANEBENCH_OK;
}

const cranebench_law kLaw = {
    CRANEBENCH_LAW_SIZES,
    "lqr",
    "discrete LQR state feedback on the linearised x-delta and y-theta channels (Riccati by "
    "doubling), with the reference's feedforward and optional integral action",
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
