#include "controllers/law_run.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "cranebench/law.h"

namespace cranebench {
namespace {

// The law's message, NUL-terminated whatever it wrote, or a stand-in when it wrote none.
std::string MessageOf(char* buffer, std::size_t size) {
  buffer[size - 1] = '\0';
  return buffer[0] == '\0' ? std::string("(no message)") : std::string(buffer);
}

constexpr std::size_t kMessageBytes = 512;

}  // namespace

cranebench_crane ToLawCrane(const CraneParameters& p) {
  cranebench_crane c;
  c.trolley_mass_kg = p.trolley_mass_kg;
  c.payload_mass_kg = p.payload_mass_kg;
  c.rope_length_m = p.rope_length_m;
  c.crane_height_m = p.crane_height_m;
  c.gravity_mps2 = p.gravity_mps2;
  c.trolley_viscous_friction_Nspm = p.trolley_viscous_friction_Nspm;
  c.trolley_coulomb_friction_N = p.trolley_coulomb_friction_N;
  c.coulomb_smoothing_mps = p.coulomb_smoothing_mps;
  c.swing_damping_Nmsprad = p.swing_damping_Nmsprad;
  return c;
}

cranebench_measurement ToLawMeasurement(const Measurement& measurement) {
  cranebench_measurement m;
  m.t_s = measurement.t;
  for (int i = 0; i < 4; ++i) {
    m.q[i] = measurement.q[i];
    m.qd[i] = measurement.qd[i];
  }
  const ShipState& s = measurement.ship;
  m.ship = {s.roll,      s.roll_rate, s.roll_acc,   s.pitch,    s.pitch_rate,
            s.pitch_acc, s.heave,     s.heave_rate, s.heave_acc};
  return m;
}

cranebench_reference ToLawReference(const ReferenceSample& reference) {
  cranebench_reference r;
  for (int i = 0; i < 2; ++i) {
    r.position_m[i] = reference.position[i];
    r.velocity_mps[i] = reference.velocity[i];
    r.acceleration_mps2[i] = reference.acceleration[i];
    r.inertial_m[i] = reference.inertial[i];
  }
  return r;
}

LawRun::LawRun(ControlLaw law, const ControllerGains& gains, std::span<const double> law_gains)
    : gains_(gains) {
  const LawSpec& spec = LawOf(law);
  name_ = spec.name;
  step_ = spec.step;
  plugin_ = spec.plugin;
  memory_ = InitialMemory(gains_);
  if (plugin_ == nullptr) return;

  law_gains_.assign(law_gains.begin(), law_gains.end());
  if (law_gains_.empty()) law_gains_ = plugin_->default_gains;
  signals_.assign(plugin_->signal_values, 0.0);
  const std::size_t words =
      (plugin_->memory_size + sizeof(std::max_align_t) - 1) / sizeof(std::max_align_t);
  if (words > 0) {
    block_ = std::make_unique<std::max_align_t[]>(words);  // value-initialised: zeroed
    std::memset(static_cast<void*>(block_.get()), 0, words * sizeof(std::max_align_t));
  }
  cranebench_init_args args;
  args.gains = law_gains_.data();
  args.gain_count = static_cast<std::uint32_t>(law_gains_.size());
  args.nominal = ToLawCrane(gains_.nominal);
  args.sample_period_s = gains_.sample_period_s;
  args.force_limit_N = gains_.force_limit_N;
  char message[kMessageBytes] = {};
  if (plugin_->api->init(&args, block_.get(), message, sizeof message) != CRANEBENCH_OK) {
    init_message_ = MessageOf(message, sizeof message);
    error_ = "law '" + name_ + "' refused to start (init): " + init_message_;
  }
}

bool LawRun::PluginStep(const Measurement& measurement, const ReferenceSample& reference,
                        ControlOutput* out) {
  const cranebench_measurement m = ToLawMeasurement(measurement);
  const cranebench_reference r = ToLawReference(reference);
  char message[kMessageBytes];
  message[0] = '\0';
  cranebench_output o;
  o.force_N[0] = o.force_N[1] = std::numeric_limits<double>::quiet_NaN();
  o.signals = signals_.data();
  o.message = message;
  o.message_size = sizeof message;
  const int status = plugin_->api->step(block_.get(), law_gains_.data(), &m, &r, &o);
  *out = ControlOutput();
  out->u_cmd = Vec2(o.force_N[0], o.force_N[1]);
  if (status != CRANEBENCH_OK) {
    error_ = "law '" + name_ + "' failed: " + MessageOf(message, sizeof message);
    return false;
  }
  return true;
}

}  // namespace cranebench
