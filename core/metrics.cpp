#include "core/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <iterator>

#include "core/error.hpp"

namespace cranebench {
namespace {

using Span = std::span<const double>;

void CheckSameLength(Span reference, const char* reference_name, Span other,
                     const char* other_name) {
  if (other.size() != reference.size()) {
    throw ParameterError(other_name, "has " + std::to_string(other.size()) + " samples, " +
                                         reference_name + " has " +
                                         std::to_string(reference.size()));
  }
}

void CheckStrictlyIncreasing(Span values, const char* name) {
  for (std::size_t k = 0; k < values.size(); ++k) {
    if (!std::isfinite(values[k])) {
      throw ParameterError(name, "is not finite at index " + std::to_string(k));
    }
    if (k > 0 && !(values[k] > values[k - 1])) {
      throw ParameterError(name, "is not strictly increasing at index " + std::to_string(k) + " (" +
                                     std::to_string(values[k - 1]) + " then " +
                                     std::to_string(values[k]) + ")");
    }
  }
}

std::optional<double> Rms(Span values) {
  if (values.empty()) return std::nullopt;
  double sum = 0.0;
  for (double v : values) sum += v * v;
  return std::sqrt(sum / static_cast<double>(values.size()));
}

std::optional<double> MaxAbs(Span values) {
  if (values.empty()) return std::nullopt;
  double m = std::abs(values.front());
  for (double v : values) m = std::max(m, std::abs(v));
  return m;
}

std::optional<double> SwingReductionTimeImpl(Span t, Span magnitude, double window_start_s,
                                             double window_end_s, double threshold,
                                             double settle_hold_s) {
  if (t.empty()) return std::nullopt;
  // Last sample at or above the threshold, searched from the end.
  std::size_t after_last_above = magnitude.size();  // index of the first sample after it
  bool found = false;
  for (std::size_t k = magnitude.size(); k-- > 0;) {
    if (magnitude[k] >= threshold) {
      after_last_above = k + 1;
      found = true;
      break;
    }
  }
  double reduction_time = 0.0;
  if (found) {
    if (after_last_above >= t.size()) return std::nullopt;  // still above at the window end
    reduction_time = t[after_last_above] - window_start_s;
  }
  if (window_end_s - (window_start_s + reduction_time) < settle_hold_s) return std::nullopt;
  return reduction_time;
}

std::optional<double> EnvelopeDecayTimeConstant(Span t, Span s, const MetricsOptions& options) {
  // 1. Envelope peaks.
  std::vector<std::size_t> peaks;
  for (std::size_t k = 1; k + 1 < s.size(); ++k) {
    if (!(s[k] > s[k - 1] && s[k] >= s[k + 1])) continue;
    bool is_peak = true;
    for (std::size_t m = k; m-- > 0 && t[k] - t[m] <= options.peak_half_width_s;) {
      if (s[m] >= s[k]) {
        is_peak = false;
        break;
      }
    }
    for (std::size_t m = k + 1; is_peak && m < s.size() && t[m] - t[k] <= options.peak_half_width_s;
         ++m) {
      if (s[m] > s[k]) is_peak = false;
    }
    if (is_peak) peaks.push_back(k);
  }
  if (peaks.size() < 3) return std::nullopt;

  // 2. From the largest peak down to the floor.
  const auto largest = std::max_element(peaks.begin(), peaks.end(),
                                        [&](std::size_t a, std::size_t b) { return s[a] < s[b]; });
  const double floor = options.decay_floor_fraction * s[*largest];
  auto end = largest;
  while (end != peaks.end() && s[*end] >= floor) ++end;
  const auto count = std::distance(largest, end);
  if (count < 3) return std::nullopt;

  // 3. Least squares of ln s vs t, centred (times relative to the first fitted peak).
  const double t0 = t[*largest];
  double mean_t = 0.0, mean_y = 0.0;
  for (auto it = largest; it != end; ++it) {
    mean_t += t[*it] - t0;
    mean_y += std::log(s[*it]);
  }
  mean_t /= static_cast<double>(count);
  mean_y /= static_cast<double>(count);
  double stt = 0.0, sty = 0.0;
  for (auto it = largest; it != end; ++it) {
    const double dt = t[*it] - t0 - mean_t;
    stt += dt * dt;
    sty += dt * (std::log(s[*it]) - mean_y);
  }
  const double slope = sty / stt;
  const double span = t[*(end - 1)] - t0;
  if (!(slope * span < std::log1p(-options.min_envelope_drop))) return std::nullopt;
  return -1.0 / slope;
}

std::optional<double> TotalVariationPerSecondImpl(Span t, Span u) {
  if (t.size() < 2) return std::nullopt;
  double variation = 0.0;
  for (std::size_t k = 0; k + 1 < u.size(); ++k) variation += std::abs(u[k + 1] - u[k]);
  return variation / (t.back() - t.front());
}

// The total variation of a zero-order-held signal (its jumps between consecutive held values) per
// second of the interval it is held over; null for no value or no duration.
std::optional<double> HeldTotalVariationPerSecond(Span u, double duration_s) {
  if (u.empty() || !(duration_s > 0.0)) return std::nullopt;
  double variation = 0.0;
  for (std::size_t k = 1; k < u.size(); ++k) variation += std::abs(u[k] - u[k - 1]);
  return variation / duration_s;
}

WindowMetrics ComputeWindow(Span t, Span swing, Span abs_delta, Span abs_theta, double start_s,
                            double end_s, const MetricsOptions& options) {
  WindowMetrics w;
  w.start_s = start_s;
  w.end_s = end_s;
  if (t.empty()) return w;
  const double peak = *std::max_element(swing.begin(), swing.end());
  w.peak_swing_rad = peak;
  w.rms_swing_rad = Rms(swing);
  w.decay_time_constant_s = EnvelopeDecayTimeConstant(t, swing, options);
  for (std::size_t j = 0; j < kSwingThresholdsRad.size(); ++j) {
    const double a = kSwingThresholdsRad[j];
    const double hold = options.settle_hold_s;
    w.t_red_swing_s[j] = SwingReductionTimeImpl(t, swing, start_s, end_s, a, hold);
    w.t_red_delta_s[j] = SwingReductionTimeImpl(t, abs_delta, start_s, end_s, a, hold);
    w.t_red_theta_s[j] = SwingReductionTimeImpl(t, abs_theta, start_s, end_s, a, hold);
  }
  if (peak > 0.0) {
    w.t_red_peak_fraction_s = SwingReductionTimeImpl(
        t, swing, start_s, end_s, kPeakFractionThreshold * peak, options.settle_hold_s);
  }
  return w;
}

}  // namespace

void MetricsOptions::Validate() const {
  if (!(settle_hold_s >= 0.0 && std::isfinite(settle_hold_s))) {
    throw ParameterError("settle_hold_s",
                         "must be finite and >= 0, got " + std::to_string(settle_hold_s));
  }
  if (!(peak_half_width_s >= 0.0 && std::isfinite(peak_half_width_s))) {
    throw ParameterError("peak_half_width_s",
                         "must be finite and >= 0, got " + std::to_string(peak_half_width_s));
  }
  if (!(decay_floor_fraction > 0.0 && decay_floor_fraction < 1.0)) {
    throw ParameterError("decay_floor_fraction",
                         "must be in (0, 1), got " + std::to_string(decay_floor_fraction));
  }
  if (!(min_envelope_drop >= 0.0 && min_envelope_drop < 1.0)) {
    throw ParameterError("min_envelope_drop",
                         "must be in [0, 1), got " + std::to_string(min_envelope_drop));
  }
}

std::optional<double> SwingReductionTime(Span time_s, Span magnitude, double window_start_s,
                                         double window_end_s, double threshold,
                                         double settle_hold_s) {
  CheckSameLength(time_s, "time_s", magnitude, "magnitude");
  CheckStrictlyIncreasing(time_s, "time_s");
  return SwingReductionTimeImpl(time_s, magnitude, window_start_s, window_end_s, threshold,
                                settle_hold_s);
}

std::optional<double> TotalVariationPerSecond(Span time_s, Span signal) {
  CheckSameLength(time_s, "time_s", signal, "signal");
  CheckStrictlyIncreasing(time_s, "time_s");
  return TotalVariationPerSecondImpl(time_s, signal);
}

namespace {

// The options valid, every signal as long as time_s, the times strictly increasing and the end
// finite: the metrics below index the signals by the samples of time_s.
void CheckMetricsInput(const MetricsInput& in, const MetricsOptions& options) {
  options.Validate();
  const Span t_all = in.time_s;
  CheckSameLength(t_all, "time_s", in.delta_rad, "delta_rad");
  CheckSameLength(t_all, "time_s", in.theta_rad, "theta_rad");
  CheckSameLength(t_all, "time_s", in.tracking_error_x_m, "tracking_error_x_m");
  CheckSameLength(t_all, "time_s", in.tracking_error_y_m, "tracking_error_y_m");
  CheckSameLength(t_all, "time_s", in.force_x_N, "force_x_N");
  CheckSameLength(t_all, "time_s", in.force_y_N, "force_y_N");
  if (!in.k_star_N.empty()) CheckSameLength(t_all, "time_s", in.k_star_N, "k_star_N");
  if (!in.k_N.empty()) CheckSameLength(t_all, "time_s", in.k_N, "k_N");
  CheckStrictlyIncreasing(t_all, "time_s");
  CheckStrictlyIncreasing(in.window_starts_s, "window_starts_s");
  if (!std::isfinite(in.end_time_s)) {
    throw ParameterError("end_time_s", "is not finite");
  }
}

// The index of the first sample of `t` at or after `time`.
std::size_t FirstAtOrAfter(Span t, double time) {
  return static_cast<std::size_t>(std::lower_bound(t.begin(), t.end(), time) - t.begin());
}

// The swing metrics of each window over the run's samples `t`: a window ends where the next one
// starts, the last at the end of the run.
std::vector<WindowMetrics> ComputeWindows(const MetricsInput& in, Span t,
                                          const MetricsOptions& options) {
  const std::size_t run_size = t.size();
  std::vector<double> swing(run_size), abs_delta(run_size), abs_theta(run_size);
  for (std::size_t k = 0; k < run_size; ++k) {
    swing[k] = std::hypot(in.delta_rad[k], in.theta_rad[k]);
    abs_delta[k] = std::abs(in.delta_rad[k]);
    abs_theta[k] = std::abs(in.theta_rad[k]);
  }
  std::vector<WindowMetrics> windows;
  for (std::size_t i = 0; i < in.window_starts_s.size(); ++i) {
    const double start = in.window_starts_s[i];
    const bool last = i + 1 == in.window_starts_s.size();
    const double end = last ? in.end_time_s : std::min(in.window_starts_s[i + 1], in.end_time_s);
    const std::size_t begin = FirstAtOrAfter(t, start);
    const std::size_t stop = last ? run_size : FirstAtOrAfter(t, in.window_starts_s[i + 1]);
    const std::size_t n = stop > begin ? stop - begin : 0;
    const Span ws(swing);
    const Span wd(abs_delta);
    const Span wt(abs_theta);
    windows.push_back(ComputeWindow(t.subspan(begin, n), ws.subspan(begin, n), wd.subspan(begin, n),
                                    wt.subspan(begin, n), start, end, options));
  }
  return windows;
}

// The tracking error's RMS and maximum over the run's samples `t` (at least one), and after the
// first kTrackingErrorSkipS.
void ComputeTrackingMetrics(const MetricsInput& in, Span t, RunMetrics& out) {
  std::vector<double> tracking_error(t.size());
  for (std::size_t k = 0; k < t.size(); ++k) {
    tracking_error[k] = std::hypot(in.tracking_error_x_m[k], in.tracking_error_y_m[k]);
  }
  const Span e(tracking_error);
  out.rms_tracking_error_m = Rms(e);
  out.max_tracking_error_m = MaxAbs(e);
  const std::size_t skip = FirstAtOrAfter(t, t.front() + kTrackingErrorSkipS);
  out.rms_tracking_error_after_5s_m = Rms(e.subspan(skip));
  out.max_tracking_error_after_5s_m = MaxAbs(e.subspan(skip));
}

// The held force: the commands of the samples before the end of the run, over [t_0, end) (see
// the header). The end and the last sample instant of a complete run agree to rounding only.
void ComputeForceMetrics(const MetricsInput& in, Span t, RunMetrics& out) {
  const double end = in.end_time_s;
  const double rounding = 1e-12 * std::max(1.0, std::abs(end));
  const std::size_t held = FirstAtOrAfter(t, end - rounding);
  const Span ux = in.force_x_N.first(held);
  const Span uy = in.force_y_N.first(held);
  out.rms_ux_N = Rms(ux);
  out.rms_uy_N = Rms(uy);
  out.max_abs_ux_N = MaxAbs(ux);
  out.max_abs_uy_N = MaxAbs(uy);
  out.chattering_ux_N_per_s = HeldTotalVariationPerSecond(ux, end - t.front());
  out.chattering_uy_N_per_s = HeldTotalVariationPerSecond(uy, end - t.front());
}

}  // namespace

RunMetrics ComputeRunMetrics(const MetricsInput& in, const MetricsOptions& options) {
  CheckMetricsInput(in, options);
  // The run: samples up to end_time_s.
  const Span t_all = in.time_s;
  const auto run_size = static_cast<std::size_t>(
      std::upper_bound(t_all.begin(), t_all.end(), in.end_time_s) - t_all.begin());
  const Span t = t_all.first(run_size);

  RunMetrics out;
  out.windows = ComputeWindows(in, t, options);
  if (run_size == 0) return out;
  ComputeTrackingMetrics(in, t, out);
  ComputeForceMetrics(in, t, out);
  if (!in.k_star_N.empty()) out.final_k_star_N = in.k_star_N[run_size - 1];
  if (!in.k_N.empty()) {
    const Span k = in.k_N.first(run_size);
    out.max_k_N = *std::max_element(k.begin(), k.end());
  }
  return out;
}

std::string ThresholdName(std::size_t j) {
  // Fixed spellings: the names are part of the output format.
  static constexpr std::array<const char*, 2> kNames = {"0.02rad", "0.05rad"};
  static_assert(kNames.size() == kSwingThresholdsRad.size());
  return kNames[j];
}

bool IsMetricName(std::string_view name) {
  bool found = false;
  RunMetrics probe;
  VisitRunWideMetrics(probe,
                      [&](const std::string& n, const auto&) { found = found || n == name; });
  // "w<digits>.<window metric>": the window's part after its prefix.
  std::size_t digits = 1;
  while (digits < name.size() && name[digits] >= '0' && name[digits] <= '9') ++digits;
  const bool leading_zero = digits > 2 && name[1] == '0';  // "w01." is no window's prefix
  if (name.size() > digits + 1 && name[0] == 'w' && digits > 1 && !leading_zero &&
      name[digits] == '.') {
    const std::string prefix(name.substr(0, digits + 1));
    WindowMetrics window;
    VisitWindowMetrics(window, prefix,
                       [&](const std::string& n, const auto&) { found = found || n == name; });
  }
  return found;
}

std::vector<NamedMetric> ListMetrics(const RunMetrics& m) {
  std::vector<NamedMetric> list;
  list.reserve(12 * m.windows.size() + 12);
  VisitMetrics(m, [&](std::string name, const auto& value) {
    list.push_back({std::move(name), std::optional<double>(value)});
  });
  return list;
}

}  // namespace cranebench
