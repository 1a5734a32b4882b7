#include "sim/closed_loop.hpp"

#include <bit>
#include <chrono>
#include <cmath>
#include <cstdint>

#include "controllers/law_run.hpp"
#include "core/error.hpp"
#include "core/format.hpp"

namespace cranebench {
namespace {

bool SameBits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

// Why the run fails at this sample ("" when it goes on). The limit applies to the force reaching
// the plant: with an actuator limit a huge (finite) command saturates; without one it is a
// blow-up. A non-finite command always is.
std::string SampleFailure(const SimulationSettings& simulation, const SampleRecord& rec,
                          const ActuatorOutput& drive) {
  if (!rec.control.u_cmd.allFinite() ||
      drive.saturated.cwiseAbs().maxCoeff() > simulation.max_force_N) {
    return "control force non-finite or above " + FormatNumber(simulation.max_force_N) +
           " N (u_cmd = [" + FormatNumber(rec.control.u_cmd[0]) + ", " +
           FormatNumber(rec.control.u_cmd[1]) + "] N)";
  }
  if (std::abs(rec.q[kDelta]) > simulation.max_swing_rad ||
      std::abs(rec.q[kTheta]) > simulation.max_swing_rad) {
    return "swing angle beyond " + FormatNumber(simulation.max_swing_rad) + " rad (divergence)";
  }
  return "";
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
  LawRun law(p.law, g, p.law_gains);
  SensorState sensor_state(p.sensors);
  Actuator actuator(g, p.actuator);

  RunOutcome outcome;
  SampleRecord rec;
  auto fail = [&](double t, std::string reason) {
    outcome.status = RunStatus::kFailed;
    outcome.reason = std::move(reason);
    outcome.failure_time_s = t;
  };
  rec.law_signals = law.signals();
  if (!law.ok()) fail(0.0, law.error());

  for (long k = 0; law.ok() && k <= n_intervals; ++k) {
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
    if (!law.Step(meas, controller_reference, true_angles ? &angles : nullptr, &rec.control)) {
      fail(t, law.error());
      break;
    }

    const ActuatorOutput drive = actuator.Step(rec.control.u_cmd);
    rec.u_applied = drive.applied;

    if (sink != nullptr) sink->OnSample(rec);
    ++outcome.samples;

    if (std::string why = SampleFailure(p.simulation, rec, drive); !why.empty()) {
      fail(t, std::move(why));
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
