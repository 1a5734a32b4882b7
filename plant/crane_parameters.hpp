// Physical parameters of the offshore container crane of the paper (Sec. IV: m_t = 3 kg,
// m_p = 0.73 kg, l = 0.32 m, h = 0.9 m) plus the optional rig effects of docs/design.md#plant. The plant uses
// the true values; every controller holds its own nominal copy.
#pragma once

namespace cranebench {

struct CraneParameters {
  double trolley_mass_kg = 3.0;
  double payload_mass_kg = 0.73;
  double rope_length_m = 0.32;
  double crane_height_m = 0.9;
  double gravity_mps2 = 9.81;
  // Trolley friction on each rail: F = c_v ẋ + F_c tanh(ẋ / v_s) (smoothed Coulomb).
  double trolley_viscous_friction_Nspm = 0.0;
  double trolley_coulomb_friction_N = 0.0;
  double coulomb_smoothing_mps = 1e-3;
  // Viscous damping torque on each swing angle: τ = c_s δ̇.
  double swing_damping_Nmsprad = 0.0;

  // Throws ParameterError naming the offending field (e.g. "payload_mass_kg").
  void Validate() const;
};

}  // namespace cranebench
