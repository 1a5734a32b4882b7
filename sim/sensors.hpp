// Rig sensors (docs/design.md#plant): what a controller measures instead of the true state. All
// effects are off by default, and then the measurement is the true state, bit for bit.
//
// The table below is laid out by hand (clang-format off: its comment reflow breaks the columns).
// clang-format off
// Per axis i of q = [x, y, δ, θ], at each sample k (T_s apart):
//   position   q̃_i = Q_i(q_i + n_i),  n_i ~ N(0, σ_i²),  Q_i(v) = r_i · round(v / r_i)
//              (r_i = 0: no quantization). The noise stands for mechanical jitter and electrical
//              noise ahead of the encoder count, so the controller only ever sees whole counts. A
//              mid-tread quantizer: the half-count offset of a real incremental encoder is ignored.
//   velocity   exact q̇_i when axis i has neither noise nor quantization; otherwise the way a real
//              controller gets it, a first-order low-pass of the backward difference:
//                 d_k = (q̃_k − q̃_{k−1}) / T_s,   v̂_k = v̂_{k−1} + α (d_k − v̂_{k−1}),
//                 α = 1 − exp(−2π f_c T_s)   (the pole of 1/(1 + s/(2π f_c)) mapped by
//                                             z = e^{sT_s}, unit gain at DC)
//              with v̂_0 = 0 and q̃_{−1} = q̃_0: the controller starts believing the crane at rest.
//              The estimate lags about atan(f/f_c) at frequency f (the difference's half-sample
//              delay is cancelled by the filter's direct feed-through) with gain
//              ≈ 1/√(1 + (f/f_c)²). White position noise of deviation σ reaches it with deviation
//              α σ/T_s · √(2/(2 − α)) ≈ α σ/T_s (0.12 σ/T_s at 20 Hz and 1 kHz).
//   ship       φ̃ = φ + n_φ, ψ̃ = ψ + n_ψ, n ~ N(0, σ_s²) (an IMU's attitude noise); the ship's
//              rates, accelerations and heave pass exact (gyro rates; an assumption, not a
//              measurement model).
// clang-format on
// Noise: a std::mt19937_64 seeded from the scenario, mapped to normals by core/random.hpp's
// GaussianNoise (Box–Muller pairs; portable, unlike std::normal_distribution). Draw order
// per sample: the axes x, y, δ, θ whose σ_i > 0, then roll and pitch if σ_s > 0. The generator
// lives in the per-run SensorState: same scenario → same bits, whatever runs in parallel, and the
// three controllers of a scenario see the same noise sequence (common random numbers).
#pragma once

#include <concepts>
#include <cstdint>
#include <random>
#include <string_view>
#include <type_traits>

#include "controllers/sliding_mode.hpp"
#include "core/fields.hpp"
#include "core/random.hpp"

namespace cranebench {

struct SensorSettings {
  Vec4 quantization = Vec4::Zero();  // r_i: m, m, rad, rad; 0 = none
  Vec4 noise_std = Vec4::Zero();     // σ_i: m, m, rad, rad
  double ship_noise_std_rad = 0.0;   // σ_s on roll and pitch
  double velocity_filter_hz = 20.0;  // f_c of the velocity estimate
  std::uint64_t seed = 1;

  bool EstimatesVelocity(int axis) const {
    return quantization[axis] > 0.0 || noise_std[axis] > 0.0;
  }
  bool any() const {
    return (quantization.array() > 0.0).any() || (noise_std.array() > 0.0).any() ||
           ship_noise_std_rad > 0.0;
  }
  // ParameterError naming the field ("quantization/x_m", "velocity_filter_hz", …): the table's
  // ranges, then the filter cutoff below the Nyquist frequency 1/(2 T_s).
  void Validate(double sample_period_s) const;
};

// The keys of the per-axis objects "quantization" and "noise_std", in the order of q.
inline constexpr std::string_view kSensorAxisKeys[] = {"x_m", "y_m", "delta_rad", "theta_rad"};

// The keys of "sensors" (core/fields.hpp).
template <class Self, class Visitor>
requires std::same_as<std::remove_const_t<Self>, SensorSettings>
void VisitFields(Self& s, Visitor&& visit) {
  visit(Field("quantization", "encoder resolution r_i per axis (m, m, rad, rad); 0 = none")
            .Unit("m, m, rad, rad")
            .Range(NonNegative())
            .Parts(kSensorAxisKeys),
        s.quantization);
  visit(Field("noise_std", "position noise σ_i per axis (m, m, rad, rad)")
            .Unit("m, m, rad, rad")
            .Range(NonNegative())
            .Parts(kSensorAxisKeys),
        s.noise_std);
  visit(Field("ship_noise_std_rad",
              "σ_s of the noise on the measured roll and pitch (their rates and accelerations stay "
              "exact)")
            .Unit("rad")
            .Range(NonNegative()),
        s.ship_noise_std_rad);
  visit(Field("velocity_filter_hz", "f_c of the velocity estimate (> 0, below 1/(2 T_s))")
            .Unit("Hz")
            .ValidatedRange(Positive()),
        s.velocity_filter_hz);
  visit(
      Field(
          "seed",
          "the noise generator's seed (>= 0): every controller of the scenario sees the same noise")
          .Unit("-"),
      s.seed);
}

// The per-run memory of the sensors: generator and velocity filters. Fixed size, no heap.
struct SensorState {
  explicit SensorState(const SensorSettings& settings) : noise(settings.seed) {}
  GaussianNoise noise;
  Vec4 previous_position = Vec4::Zero();
  Vec4 velocity_estimate = Vec4::Zero();
  bool started = false;
};

// The measurement at sample t from the true q, q̇ and ship motion; advances the state. No heap
// allocation, no exceptions.
Measurement MeasureState(const SensorSettings& settings, double sample_period_s, SensorState* state,
                         double t, const Vec4& q, const Vec4& qd, const ShipState& ship);

}  // namespace cranebench
