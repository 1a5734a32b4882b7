#include "harness/tune/objective.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace cranebench {
namespace {

// L_ri: the nominal windows of a run of `scenario`, whether or not the run reached them.
std::vector<double> WindowLengths(const Scenario& scenario) {
  const std::vector<double>& starts = scenario.window_starts_s;
  std::vector<double> lengths;
  for (std::size_t i = 0; i < starts.size(); ++i) {
    const double end = i + 1 < starts.size() ? starts[i + 1] : scenario.simulation.duration_s;
    lengths.push_back(end - starts[i]);
  }
  return lengths;
}

std::optional<double> ThresholdTime(const WindowMetrics& w, TuneObjective::Threshold threshold) {
  switch (threshold) {
    case TuneObjective::Threshold::k002Rad:
      return w.t_red_swing_s[0];
    case TuneObjective::Threshold::k005Rad:
      return w.t_red_swing_s[1];
    case TuneObjective::Threshold::k10Pct:
      return w.t_red_peak_fraction_s;
  }
  return std::nullopt;
}

// A metric the objective can use: finite, else "none" (it scores 0).
std::optional<double> Finite(std::optional<double> v) {
  return v && std::isfinite(*v) ? v : std::nullopt;
}

std::optional<double> Sum(std::optional<double> a, std::optional<double> b) {
  if (!a && !b) return std::nullopt;
  return a.value_or(0.0) + b.value_or(0.0);
}

double Excess(std::optional<double> value, double limit) {
  return value ? std::max(0.0, *value / limit - 1.0) : 0.0;
}

// w · sum / R, and 0 for a weight of 0 whatever the sum (0 · inf is no penalty, not NaN).
double Penalty(double weight, double sum, double count) {
  return weight == 0.0 ? 0.0 : weight * sum / count;
}

}  // namespace

TuneScore ScoreTrainingRuns(const TuneObjective& o, const std::vector<Scenario>& training,
                            const std::vector<RunSummary>& runs) {
  if (runs.size() != training.size() || runs.empty()) {
    throw std::logic_error("ScoreTrainingRuns: " + std::to_string(runs.size()) + " runs for " +
                           std::to_string(training.size()) + " training scenarios");
  }
  std::vector<TuneRunScore> scores;
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const RunSummary& run = runs[k];
    const RunMetrics& m = run.metrics;
    TuneRunScore r;
    r.scenario = run.scenario;
    r.status = std::string(StatusName(run.outcome.status));
    r.reason = run.outcome.reason;
    const bool ok = run.outcome.status == RunStatus::kOk;
    const std::size_t windows = training[k].window_starts_s.size();
    for (std::size_t i = 0; i < windows; ++i) {
      std::optional<double> t;
      if (ok && i < m.windows.size()) t = Finite(ThresholdTime(m.windows[i], o.threshold));
      r.t_red_s.push_back(t);
    }
    r.chattering_N_per_s = Sum(Finite(m.chattering_ux_N_per_s), Finite(m.chattering_uy_N_per_s));
    r.tracking_error_m = Finite(m.rms_tracking_error_after_5s_m);
    const auto ux = Finite(m.max_abs_ux_N), uy = Finite(m.max_abs_uy_N);
    if (ux || uy) r.max_abs_u_N = std::max(ux.value_or(0.0), uy.value_or(0.0));
    scores.push_back(std::move(r));
  }
  return ScoreRunScores(o, training, std::move(scores));
}

TuneScore ScoreRunScores(const TuneObjective& o, const std::vector<Scenario>& training,
                         std::vector<TuneRunScore> runs) {
  if (runs.size() != training.size() || runs.empty()) {
    throw std::logic_error("ScoreRunScores: " + std::to_string(runs.size()) + " runs for " +
                           std::to_string(training.size()) + " training scenarios");
  }
  TuneScore score;
  double time_sum = 0.0, chattering_sum = 0.0, tracking_sum = 0.0;
  std::size_t windows = 0, failed = 0;
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const TuneRunScore& r = runs[k];
    const std::vector<double> lengths = WindowLengths(training[k]);
    if (r.t_red_s.size() != lengths.size()) {
      throw std::logic_error("ScoreRunScores: " + std::to_string(r.t_red_s.size()) +
                             " windows for the " + std::to_string(lengths.size()) + " of " +
                             training[k].name);
    }
    for (std::size_t i = 0; i < lengths.size(); ++i) time_sum += r.t_red_s[i].value_or(lengths[i]);
    windows += lengths.size();
    if (r.status == StatusName(RunStatus::kOk)) {
      chattering_sum += Excess(r.chattering_N_per_s, o.chattering_limit_N_per_s);
      tracking_sum += Excess(r.tracking_error_m, o.tracking_limit_m);
    } else {
      ++failed;
    }
  }
  const auto count = static_cast<double>(runs.size());
  score.time_s = windows > 0 ? time_sum / static_cast<double>(windows) : 0.0;
  score.chattering_s = Penalty(o.chattering_weight_s, chattering_sum, count);
  score.tracking_s = Penalty(o.tracking_weight_s, tracking_sum, count);
  score.failure_s = Penalty(o.failure_weight_s, static_cast<double>(failed), count);
  score.objective_s = score.time_s + score.chattering_s + score.tracking_s + score.failure_s;
  score.runs = std::move(runs);
  return score;
}

}  // namespace cranebench
