// Comparing a run with a reference run of the same problem: the accuracy bar of the integrators
// (README "Accuracy bar"), checked in CI by tests/harness/test_integrator_accuracy.cpp and
// measured for every candidate by bench/integrator_study.cpp.
//
//   trajectory   max_k |q_k − q_k^ref| per coordinate over every sample k both runs have
//                (q = x, y [m], δ, θ [rad], at the full sample rate, no interpolation: both runs
//                sample at the same instants t_k = k·T_s)
//   metrics      per metric of ListMetrics, the relative change |a − r| / |r|; equal values
//                (0 = 0 included) are 0, any change from r = 0 is infinite, and a metric that is
//                null or non-finite in exactly one run is a mismatch (a t_red that is "never" in
//                one run and finite in the other); both null is agreement.
// The swing metrics are the window metrics w<i>.* but their start and end times.
#pragma once

#include <algorithm>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/metrics.hpp"
#include "sim/closed_loop.hpp"
#include "sim/run_recorder.hpp"

namespace cranebench {

// A sink that keeps what a comparison needs: the run's full-rate metric channels (a RunRecorder
// without a trace) and q of every sample.
class TrajectoryRecorder : public SampleSink {
 public:
  TrajectoryRecorder(long expected_samples, bool adaptive_gains);
  void OnSample(const SampleRecord& r) override;

  const RunRecorder& recorder() const { return recorder_; }
  const std::vector<Vec4>& q() const { return q_; }
  // FNV-1a over the bits of every q: equal hashes tell two settings that computed the same run.
  std::uint64_t hash() const { return hash_; }

 private:
  RunRecorder recorder_;
  std::vector<Vec4> q_;
  std::uint64_t hash_ = 1469598103934665603ULL;
};

struct TrajectoryDifference {
  Vec4 max_abs = Vec4::Zero();  // per coordinate x, y [m], δ, θ [rad]
  long compared_samples = 0;    // the samples both runs have
  double trolley_m() const { return std::max(max_abs[kX], max_abs[kY]); }
  double angles_rad() const { return std::max(max_abs[kDelta], max_abs[kTheta]); }
};

TrajectoryDifference CompareTrajectories(const TrajectoryRecorder& run,
                                         const TrajectoryRecorder& reference);

// |a − r| / |r| as defined above; nullopt for a mismatch.
std::optional<double> RelativeChange(const std::optional<double>& a,
                                     const std::optional<double>& r);
bool IsSwingMetric(const std::string& name);

struct MetricComparison {
  std::map<std::string, std::optional<double>> swing;  // per swing metric; nullopt: mismatch
  std::vector<std::string> mismatches;                 // swing metrics null in one run only
  double max_swing_comparable = 0.0;                   // over the swing metrics both runs have
  std::string worst_swing_metric;                      // where max_swing_comparable is reached
  double max_other = 0.0;  // the run metrics (tracking, force, gains); a mismatch is infinite
  // The largest swing change, infinite when there is a mismatch.
  double max_swing() const;
};

// One run recorded for a comparison: its outcome, its trajectory and its metrics over the given
// windows (ending at the failure time of a failed run).
struct ComparedRun {
  RunOutcome outcome;
  std::unique_ptr<TrajectoryRecorder> trajectory;
  std::vector<NamedMetric> metrics;
};
ComparedRun RecordComparedRun(const ClosedLoopProblem& problem,
                              const std::vector<double>& window_starts_s);

MetricComparison CompareMetrics(const std::vector<NamedMetric>& run,
                                const std::vector<NamedMetric>& reference);

}  // namespace cranebench
