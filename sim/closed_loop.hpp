// Sampled-data closed loop (docs/design.md#controllers and #simulation): at each sample instant t_k
// = k T_s the sensors measure the plant (sim/sensors.hpp: exact by default), the controller
// computes u_cmd; the actuator (sim/actuator.hpp) limits it per axis, limits its rate, and delays
// it by whole samples; the plant integrates with that force held over [t_k, t_{k+1}).
//
// A run ends early, with status kFailed and a reason, when the integrator fails, the state or the
// commanded force becomes non-finite or exceeds max_force_N (1e9 N), or a swing angle leaves
// ±max_swing_rad (1.45 rad). A failure is data, never an exception.
//
// Each sample is handed to a SampleSink (sim/run_recorder traces and computes metrics from it); the
// loop itself neither allocates per sample nor does I/O.
#pragma once

#include <atomic>
#include <concepts>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include "controllers/controller.hpp"
#include "plant/integrator.hpp"
#include "sim/actuator.hpp"
#include "sim/sensors.hpp"

namespace cranebench {

// The swing angle beyond which a run has diverged (max_swing_rad's default, ≈ 83°), and the
// largest swing an initial state may start from.
inline constexpr double kDivergenceSwingRad = 1.45;
// At most this many samples per run (duration_s / sample_period_s): 1e8 is 27.8 h at 1 kHz. The
// reader and RunClosedLoop refuse more through SimulationSettings::Validate.
inline constexpr double kMaxSamplesPerRun = 1e8;

struct SimulationSettings {
  double duration_s = 100.0;
  IntegratorSettings integrator;
  double max_swing_rad = kDivergenceSwingRad;
  double max_force_N = 1e9;

  // ParameterError naming the field: the table's ranges, then T_s ≤ duration_s ("sample_period_s",
  // the key beside duration_s in a scenario's "simulation") and at most kMaxSamplesPerRun samples.
  void Validate(double sample_period_s) const;
};

// The keys of "simulation" but sample_period_s (kSamplePeriodField: a controller's T_s), in the
// order the reader reads them (core/fields.hpp).
template <class Self, class Visitor>
requires std::same_as<std::remove_const_t<Self>, SimulationSettings>
void VisitFields(Self& s, Visitor&& visit) {
  visit(Field("duration_s",
              "T_end, the run's length; at most 1e8 samples (duration_s / sample_period_s)")
            .Unit("s")
            .Range(Positive()),
        s.duration_s);
  visit(Field("max_swing_rad", "|δ| or |θ| beyond it ends the run as diverged")
            .Unit("rad")
            .Range(InRange(1e-6, 1.5)),
        s.max_swing_rad);
  visit(Field("max_force_N",
              "the (limited) force beyond it, or a non-finite command, ends the run as diverged")
            .Unit("N")
            .Range(Positive()),
        s.max_force_N);
  visit(Field("integrator", "the plant's integrator"), s.integrator);
}

// Everything known at one sample instant t_k (after the controller ran, before integrating).
struct SampleRecord {
  double t = 0.0;
  Vec4 q = Vec4::Zero(), qd = Vec4::Zero();
  ReferenceSample reference;      // the true target in the crane frame (true attitude), for metrics
  ControlOutput control;          // computed with the target mapped through the measured attitude
  Vec2 u_applied = Vec2::Zero();  // after the force limit, the rate limit and the delay
  Measurement measured;           // what the controller saw (sensors applied)
  ShipState ship;
  Vec3 payload_position = Vec3::Zero();
  Vec3 payload_force = Vec3::Zero();  // F(t), inertial
  Vec4 disturbance = Vec4::Zero();    // Q_d(t) = Δ + J_lᵀ F
  // A loaded law's traced signals at this sample (controllers/plugin_law.hpp); empty otherwise.
  std::span<const double> law_signals;
};

class SampleSink {
 public:
  virtual ~SampleSink() = default;
  virtual void OnSample(const SampleRecord& record) = 0;
};

// kCancelled: stopped from outside (SIGINT) before the end; such a run is not a result.
enum class RunStatus { kOk, kFailed, kCancelled };

struct RunOutcome {
  RunStatus status = RunStatus::kOk;
  std::string reason;  // empty when ok
  double failure_time_s = 0.0;
  long samples = 0;  // samples handed to the sink
  SolverStats solver;
  double wall_time_s = 0.0;
};

struct ClosedLoopProblem {
  const Plant* plant = nullptr;
  ControlLaw law = ControlLaw::kPassive;
  ControllerGains gains;  // a loaded law: the nominal parameters, T_s and the actuator's keys
  // A loaded law's own gains, one per slot (PluginGainTable), checked; empty: its defaults.
  std::vector<double> law_gains;
  ReferenceSettings reference;
  SimulationSettings simulation;
  Vec8 initial_state = Vec8::Zero();
  SensorSettings sensors;
  ActuatorSettings actuator;
  // Polled every 1000 samples; when it reads true the run stops with kCancelled. May be null.
  const std::atomic<bool>* cancel = nullptr;
};

// Validates the gains, the simulation, the sensor and the actuator settings first (ParameterError
// naming the field, before any sample), so a problem built in code gets the loader's checks.
RunOutcome RunClosedLoop(const ClosedLoopProblem& problem, SampleSink* sink);

}  // namespace cranebench
