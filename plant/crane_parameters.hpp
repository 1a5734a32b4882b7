// Physical parameters of the offshore container crane of the paper (Sec. IV: m_t = 3 kg,
// m_p = 0.73 kg, l = 0.32 m, h = 0.9 m) plus the optional rig effects of docs/design.md#plant. The
// plant uses the true values; every controller holds its own nominal copy.
#pragma once

#include <concepts>
#include <type_traits>

#include "core/fields.hpp"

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

  // Throws ParameterError naming the offending field (e.g. "payload_mass_kg"): the table's
  // ranges (VisitFields).
  void Validate() const;
};

// The keys of "plant" and "nominal" (core/fields.hpp). Beyond the upper bounds the numbers stop
// describing a crane and the ODE becomes needlessly stiff.
template <class Self, class Visitor>
requires std::same_as<std::remove_const_t<Self>, CraneParameters>
void VisitFields(Self& p, Visitor&& visit) {
  visit(Field("trolley_mass_kg", "m_t, the trolley")
            .Unit("kg")
            .Range(Positive())
            .ThenRange(AtMost(1e7, "(a gantry trolley)")),
        p.trolley_mass_kg);
  visit(Field("payload_mass_kg", "m_p, the container")
            .Unit("kg")
            .Range(Positive())
            .ThenRange(AtMost(1e6, "(a heavy-lift container)")),
        p.payload_mass_kg);
  visit(Field("rope_length_m", "l, the rope")
            .Unit("m")
            .Range(Positive())
            .ThenRange(AtMost(1e3, "(a hoisting rope)")),
        p.rope_length_m);
  visit(Field("crane_height_m", "h, the crane above the ship's roll and pitch axes")
            .Unit("m")
            .Range(Positive())
            .ThenRange(AtMost(1e3, "(a crane boom)")),
        p.crane_height_m);
  visit(Field("gravity_mps2", "g")
            .Unit("m/s^2")
            .Range(Positive())
            .ThenRange(AtMost(1e3, "(a planet)")),
        p.gravity_mps2);
  visit(Field("trolley_viscous_friction_Nspm",
              "c_v in the trolley friction F = c_v ẋ + F_c tanh(ẋ/v_s) on each rail")
            .Unit("N s/m")
            .Range(NonNegative()),
        p.trolley_viscous_friction_Nspm);
  visit(Field("trolley_coulomb_friction_N", "F_c of the trolley friction on each rail")
            .Unit("N")
            .Range(NonNegative()),
        p.trolley_coulomb_friction_N);
  visit(Field("coulomb_smoothing_mps", "v_s of the smoothed Coulomb friction F_c tanh(ẋ / v_s)")
            .Unit("m/s")
            .Range(Positive()),
        p.coulomb_smoothing_mps);
  visit(Field("swing_damping_Nmsprad", "c_s of the damping torque on each swing angle")
            .Unit("N m s/rad")
            .Range(NonNegative()),
        p.swing_damping_Nmsprad);
}

}  // namespace cranebench
