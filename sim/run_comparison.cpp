#include "sim/run_comparison.hpp"

#include <cmath>
#include <cstring>
#include <limits>
#include <set>

namespace cranebench {

TrajectoryRecorder::TrajectoryRecorder(long expected_samples, bool adaptive_gains)
    : recorder_(0, expected_samples, adaptive_gains) {
  q_.reserve(static_cast<std::size_t>(std::max(0L, expected_samples)));
}

void TrajectoryRecorder::OnSample(const SampleRecord& r) {
  recorder_.OnSample(r);
  q_.push_back(r.q);
  for (int i = 0; i < 4; ++i) {
    unsigned char bytes[sizeof(double)];
    std::memcpy(bytes, &r.q[i], sizeof bytes);
    for (unsigned char b : bytes) hash_ = (hash_ ^ b) * 1099511628211ULL;
  }
}

TrajectoryDifference CompareTrajectories(const TrajectoryRecorder& run,
                                         const TrajectoryRecorder& reference) {
  TrajectoryDifference d;
  const std::size_t n = std::min(run.q().size(), reference.q().size());
  for (std::size_t k = 0; k < n; ++k) {
    d.max_abs = d.max_abs.cwiseMax((run.q()[k] - reference.q()[k]).cwiseAbs());
  }
  d.compared_samples = static_cast<long>(n);
  return d;
}

std::optional<double> RelativeChange(const std::optional<double>& a,
                                     const std::optional<double>& r) {
  const bool fa = a && std::isfinite(*a);
  const bool fr = r && std::isfinite(*r);
  if (!fa && !fr) return 0.0;
  if (fa != fr) return std::nullopt;
  if (*a == *r) return 0.0;
  if (*r == 0.0) return std::numeric_limits<double>::infinity();
  return std::abs(*a - *r) / std::abs(*r);
}

bool IsSwingMetric(const std::string& name) {
  if (name.empty() || name[0] != 'w') return false;
  const std::size_t dot = name.find('.');
  if (dot == std::string::npos) return false;
  const std::string metric = name.substr(dot + 1);
  return metric != "start_s" && metric != "end_s";
}

ComparedRun RecordComparedRun(const ClosedLoopProblem& problem,
                              const std::vector<double>& window_starts_s) {
  ComparedRun run;
  const double duration_s = problem.simulation.duration_s;
  const long expected = std::lround(duration_s / problem.gains.sample_period_s) + 1;
  run.trajectory = std::make_unique<TrajectoryRecorder>(expected, LawOf(problem.law).adaptive);
  run.outcome = RunClosedLoop(problem, run.trajectory.get());
  const double end = run.outcome.status == RunStatus::kOk ? duration_s : run.outcome.failure_time_s;
  run.metrics = ListMetrics(run.trajectory->recorder().ComputeMetrics(window_starts_s, end));
  return run;
}

double MetricComparison::max_swing() const {
  return mismatches.empty() ? max_swing_comparable : std::numeric_limits<double>::infinity();
}

MetricComparison CompareMetrics(const std::vector<NamedMetric>& run,
                                const std::vector<NamedMetric>& reference) {
  MetricComparison c;
  std::map<std::string, std::optional<double>> ref_values;
  for (const NamedMetric& m : reference) ref_values[m.name] = m.value;
  std::set<std::string> seen;
  for (const NamedMetric& m : run) {
    seen.insert(m.name);
    const auto it = ref_values.find(m.name);
    // A window the reference has not (it failed earlier) is a mismatch of each of its metrics.
    const std::optional<double> r = it == ref_values.end() ? std::nullopt : it->second;
    const std::optional<double> change = RelativeChange(m.value, r);
    if (IsSwingMetric(m.name)) {
      c.swing[m.name] = change;
      if (!change) {
        c.mismatches.push_back(m.name);
      } else if (c.worst_swing_metric.empty() || *change > c.max_swing_comparable) {
        c.max_swing_comparable = *change;
        c.worst_swing_metric = m.name;
      }
    } else if (m.name.rfind("w", 0) != 0) {
      c.max_other = std::max(c.max_other, change.value_or(std::numeric_limits<double>::infinity()));
    }
  }
  for (const auto& [name, value] : ref_values) {
    if (seen.count(name) == 0 && IsSwingMetric(name)) {
      c.swing[name] = std::nullopt;
      c.mismatches.push_back(name);
    }
  }
  return c;
}

}  // namespace cranebench
