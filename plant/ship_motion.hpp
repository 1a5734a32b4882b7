// Prescribed ship motion (docs/design.md#ship-motion): roll φ(t), pitch ψ(t), heave z(t) with
// analytic first and second derivatives.
//
//   `harmonics`: c(t) = offset + Σ_k A_k sin(2π f_k t + φ0_k)
//                ċ(t) = Σ_k A_k ω_k cos(ω_k t + φ0_k),  c̈(t) = −Σ_k A_k ω_k² sin(ω_k t + φ0_k)
//   `spectrum`:  a wave spectrum compiled into harmonics (plant/ship_spectrum.hpp).
//   `table`:     a measured record, cubic-spline interpolated (plant/ship_table.hpp).
//
// When every moving channel has the same list of frequencies (a spectrum: one wave train shaped
// three ways), each frequency's sin and cos are computed once for all channels:
//   A sin(ωt + φ0) = P sin ωt + Q cos ωt,  P = A cos φ0,  Q = A sin φ0.
// Otherwise (the shipped Sea State 3 record) each channel is summed as written above.
//
// The default Sea State 3 record of the paper-reproduction scenarios: roll 2.0°@0.125 Hz (phase 0)
// + 0.5°@0.25 Hz (0.7 rad); pitch 1.5°@0.10 Hz (0.3 rad) + 0.4°@0.20 Hz (1.1 rad); no heave.
#pragma once

#include <memory>
#include <vector>

#include "core/types.hpp"

namespace cranebench {

class ShipTable;

struct Harmonic {
  double amplitude = 0.0;     // rad (roll, pitch) or m (heave)
  double frequency_hz = 0.0;  // ≥ 0
  double phase_rad = 0.0;
};

struct MotionChannel {
  double offset = 0.0;
  std::vector<Harmonic> harmonics;
};

class ShipMotion {
 public:
  ShipMotion() = default;  // the ship at rest
  ShipMotion(MotionChannel roll, MotionChannel pitch, MotionChannel heave);
  // A measured record; the table is shared (immutable) between copies.
  explicit ShipMotion(std::shared_ptr<const ShipTable> table);

  static ShipMotion SeaState3();

  ShipState Sample(double t) const;
  bool still() const { return still_; }

  // The harmonics channels (empty for a table).
  const MotionChannel& roll() const { return roll_; }
  const MotionChannel& pitch() const { return pitch_; }
  const MotionChannel& heave() const { return heave_; }
  const ShipTable* table() const { return table_.get(); }

  // A harmonic's constants, computed once with the very operations a sample would repeat
  // (ω = 2π f, then A ω and A ω ω left to right), so every sample is the same to the bit.
  struct CompiledHarmonic {
    double omega, phase, amplitude, amplitude_omega, amplitude_omega2;
  };

 private:
  struct SharedFrequency {
    double omega;
    double p[3], q[3];  // roll, pitch, heave
  };

  MotionChannel roll_, pitch_, heave_;
  std::vector<CompiledHarmonic> compiled_[3];  // roll, pitch, heave
  std::vector<SharedFrequency> shared_;        // non-empty: the shared-frequency path
  std::shared_ptr<const ShipTable> table_;
  bool still_ = true;
};

}  // namespace cranebench
