// Between the project's types and the law interface's, and a small closed loop on the project's
// crane model for the tests of the example laws: the measured state is the true one, the force is
// limited per axis and held over each sample, the plant integrated by classical RK4 at T_s (the
// laws, not the integrator, are under test). The ship is the shipped Sea State 3 record and the
// reference the paper's circle (35): c1-waves and c3-initial-swing but for the integrator.
#pragma once

#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

#include "controllers/controller.hpp"
#include "controllers/law_run.hpp"
#include "controllers/reference.hpp"
#include "cranebench/law.h"
#include "plant/crane_model.hpp"
#include "plant/crane_parameters.hpp"
#include "plant/ship_motion.hpp"

namespace cranebench::law_test {

// The host's conversions (controllers/law_run.hpp), under the names these tests use.
inline cranebench_crane ToCrane(const CraneParameters& p) {
  return ToLawCrane(p);
}
inline cranebench_measurement ToMeasurement(const Measurement& m) {
  return ToLawMeasurement(m);
}
inline cranebench_reference ToReference(const ReferenceSample& r) {
  return ToLawReference(r);
}

// q̈ of the crane at (t, q, q̇) under the trolley forces u.
using LoopDerivative =
    std::function<void(double t, const Vec4& q, const Vec4& qd, const Vec2& u, Vec4* qdd)>;

// One classical RK4 step of (q, q̇) over [t, t + h] with u held.
inline void Rk4Step(const LoopDerivative& derivative, double t, double h, const Vec2& u, Vec4* q,
                    Vec4* qd) {
  Vec4 a1, a2, a3, a4;
  derivative(t, *q, *qd, u, &a1);
  const Vec4 q2 = *q + 0.5 * h * *qd, v2 = *qd + 0.5 * h * a1;
  derivative(t + 0.5 * h, q2, v2, u, &a2);
  const Vec4 q3 = *q + 0.5 * h * v2, v3 = *qd + 0.5 * h * a2;
  derivative(t + 0.5 * h, q3, v3, u, &a3);
  const Vec4 q4 = *q + h * v3, v4 = *qd + h * a3;
  derivative(t + h, q4, v4, u, &a4);
  *q += (h / 6.0) * (*qd + 2.0 * v2 + 2.0 * v3 + v4);
  *qd += (h / 6.0) * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
}

// The commanded force at a sample, before the limit.
using LoopController = std::function<Vec2(const Measurement&, const ReferenceSample&)>;

struct LoopSample {
  Measurement measurement;
  ReferenceSample reference;
};

// The samples t = 0, T_s, ..., up to duration_s, from q(0) = q0 at rest; the force limited to
// ±force_limit_N per axis.
inline std::vector<LoopSample> RunCraneLoop(const CraneParameters& plant, const Vec4& q0,
                                            double duration_s, double sample_period_s,
                                            double force_limit_N, const LoopController& control) {
  const ShipMotion ship = ShipMotion::SeaState3();
  const ReferenceSettings reference;  // the paper's circle (35): centre (0.3, 0.3), 0.12 m
  auto derivative = [&](double t, const Vec4& q, const Vec4& qd, const Vec2& u, Vec4* qdd) {
    CraneModel model;
    ComputeCraneModel(plant, q, qd, ship.Sample(t), &model);
    *qdd = SolveAcceleration(model, Vec4(u[0], u[1], 0.0, 0.0));
  };
  std::vector<LoopSample> samples;
  Vec4 q = q0, qd = Vec4::Zero();
  const long steps = std::lround(duration_s / sample_period_s);
  for (long k = 0; k <= steps; ++k) {
    const double t = static_cast<double>(k) * sample_period_s;
    LoopSample s;
    s.measurement.t = t;
    s.measurement.q = q;
    s.measurement.qd = qd;
    s.measurement.ship = ship.Sample(t);
    s.reference = EvaluateReference(reference, plant.crane_height_m, t, s.measurement.ship);
    samples.push_back(s);
    const Vec2 u = SaturateForce(control(s.measurement, s.reference), force_limit_N);
    if (!u.allFinite() || !q.allFinite()) break;
    Rk4Step(derivative, t, sample_period_s, u, &q, &qd);
  }
  return samples;
}

// The largest |δ| or |θ| of the samples with from_s ≤ t ≤ to_s.
inline double PeakSwing(const std::vector<LoopSample>& samples, double from_s,
                        double to_s = HUGE_VAL) {
  double peak = 0.0;
  for (const LoopSample& s : samples) {
    if (s.measurement.t < from_s || s.measurement.t > to_s) continue;
    peak = std::max({peak, std::abs(s.measurement.q[2]), std::abs(s.measurement.q[3])});
  }
  return peak;
}

}  // namespace cranebench::law_test
