#include "sim/closed_loop.hpp"

#include <bit>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <vector>

#include "core/error.hpp"
#include "core/format.hpp"

namespace cranebench {
namespace {

bool SameBits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

}  // namespace

void SimulationSettings::Validate(double sample_period_s) const {
  CheckFieldRanges(*this);
  if (sample_period_s > duration_s) {
    throw ParameterError("sample_period_s", "must not exceed duration_s (" +
                                                FormatNumber(duration_s) + " s), got " +
                                                FormatNumber(sample_period_s));
  }
  if (duration_s / sample_period_s > kMaxSamplesPerRun) {
    // "1e8", not FormatNumber's "1e+08".
    const std::string limit =
        "1e" + std::to_string(static_cast<int>(std::lround(std::log10(kMaxSamplesPerRun))));
    throw ParameterError("duration_s", "more than " + limit + " samples (" +
                                           FormatNumber(duration_s) + " s at " +
                                           FormatNumber(sample_period_s) + " s): refused");
  }
}

void ActuatorSettings::Validate() const {
  CheckFieldRanges(*this);
}

RunOutcome RunClosedLoop(const ClosedLoopProblem& p, SampleSink* sink) {
  const auto wall_start = std::chrono::steady_clock::now();
  const ControllerGains& g = p.gains;
  const double ts = g.sample_period_s;
  g.Validate();
  p.simulation.Validate(ts);
  p.sensors.Validate(ts);
  p.actuator.Validate();
  if (p.plant == nullptr) throw ParameterError("plant", "no plant given");
  const Plant& plant = *p.plant;
  const long n_intervals = std::lround(p.simulation.duration_s / ts);

  PlantIntegrator integrator(plant, p.simulation.integrator, 0.0, p.initial_state);
  ControllerMemory memory = InitialMemory(g);
  SensorState sensor_state(p.sensors);
  const bool rate_limited = std::isfinite(p.actuator.rate_limit_N_per_s);
  const double max_step_N = p.actuator.rate_limit_N_per_s * ts;
  Vec2 rate_limited_force = Vec2::Zero();  // the drive starts at rest
  // Ring buffer for the actuator delay: the force applied at sample k was commanded at k − d.
  std::vector<Vec2> delay_line(static_cast<std::size_t>(g.delay_samples) + 1, Vec2::Zero());

  RunOutcome outcome;
  SampleRecord rec;
  auto fail = [&](double t, std::string reason) {
    outcome.status = RunStatus::kFailed;
    outcome.reason = std::move(reason);
    outcome.failure_time_s = t;
  };

  for (long k = 0; k <= n_intervals; ++k) {
    const double t = static_cast<double>(k) * ts;  // exact sample instants, no accumulated drift
    const Vec8& y = integrator.state();
    rec.t = t;
    rec.q = y.head<4>();
    rec.qd = y.tail<4>();
    if (!y.allFinite()) {
      fail(t, "state non-finite");
      break;
    }
    // The plant at the sample instant: for the one-step methods the last stage of the step that
    // ended here, so observing costs no model evaluation.
    const Plant::Snapshot snap = plant.Observe(integrator.evaluation());
    rec.ship = snap.ship;
    rec.payload_position = snap.model.payload_position;
    rec.payload_force = snap.payload_force;
    rec.disturbance = snap.generalized;

    rec.measured = MeasureState(p.sensors, ts, &sensor_state, t, rec.q, rec.qd, snap.ship);
    const Measurement& meas = rec.measured;
    // The plant model's sines and cosines are those of the true angles: the reference and, when
    // the measured angles are the true ones bit for bit, the law's model reuse them.
    const CraneAngles& angles = snap.model.angles;
    // The true crane-frame target (from the true attitude) is what the metrics and the `target`
    // trace measure the trolley against; the controller maps the inertial target with the attitude
    // it measured, which differs only when the ship angles are noisy.
    rec.reference = EvaluateReference(p.reference, g.nominal.crane_height_m, t, snap.ship,
                                      angles.roll, angles.pitch);
    const ReferenceSample controller_reference =
        p.sensors.ship_noise_std_rad > 0.0
            ? EvaluateReference(p.reference, g.nominal.crane_height_m, t, meas.ship)
            : rec.reference;
    const bool true_angles =
        SameBits(meas.q[kDelta], rec.q[kDelta]) && SameBits(meas.q[kTheta], rec.q[kTheta]) &&
        SameBits(meas.ship.roll, snap.ship.roll) && SameBits(meas.ship.pitch, snap.ship.pitch);
    rec.control = ControllerStep(p.law, g, &memory, meas, controller_reference,
                                 true_angles ? &angles : nullptr);

    const Vec2 limited = SaturateForce(rec.control.u_cmd, g.force_limit_N);
    if (rate_limited) {
      rate_limited_force +=
          (limited - rate_limited_force).cwiseMax(-max_step_N).cwiseMin(max_step_N);
    } else {
      rate_limited_force = limited;
    }
    delay_line[static_cast<std::size_t>(k % static_cast<long>(delay_line.size()))] =
        rate_limited_force;
    // (k − d) mod (d + 1) = (k + 1) mod (d + 1); slots not yet written hold zero.
    rec.u_applied =
        delay_line[static_cast<std::size_t>((k + 1) % static_cast<long>(delay_line.size()))];

    if (sink != nullptr) sink->OnSample(rec);
    ++outcome.samples;

    // The limit applies to the force reaching the plant: with an actuator limit a huge (finite)
    // command saturates; without one it is a blow-up. A non-finite command always is.
    if (!rec.control.u_cmd.allFinite() ||
        limited.cwiseAbs().maxCoeff() > p.simulation.max_force_N) {
      fail(t, "control force non-finite or above " + FormatNumber(p.simulation.max_force_N) +
                  " N (u_cmd = [" + FormatNumber(rec.control.u_cmd[0]) + ", " +
                  FormatNumber(rec.control.u_cmd[1]) + "] N)");
      break;
    }
    if (std::abs(rec.q[kDelta]) > p.simulation.max_swing_rad ||
        std::abs(rec.q[kTheta]) > p.simulation.max_swing_rad) {
      fail(t,
           "swing angle beyond " + FormatNumber(p.simulation.max_swing_rad) + " rad (divergence)");
      break;
    }
    if (k == n_intervals) break;
    if (p.cancel != nullptr && k % 1000 == 0 && p.cancel->load(std::memory_order_relaxed)) {
      outcome.status = RunStatus::kCancelled;
      outcome.reason = "cancelled";
      outcome.failure_time_s = t;
      break;
    }
    const IntegrationStatus st =
        integrator.AdvanceTo(static_cast<double>(k + 1) * ts, rec.u_applied);
    if (!st.ok) {
      fail(integrator.time(), "solver: " + st.reason);
      break;
    }
  }
  outcome.solver = integrator.stats();
  outcome.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return outcome;
}

}  // namespace cranebench
