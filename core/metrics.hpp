// Per-run metrics of docs/design.md#metrics: pure functions over the full-rate sampled signals of
// one run. No I/O, no state; output/run_outputs writes the list of ListMetrics() to JSON
// (null for std::nullopt) and CSV.
//
// Definitions (samples t_k strictly increasing; all windows and the run use the samples themselves,
// no interpolation; inputs are expected finite, non-finite values propagate):
//   swing             s_k = √(δ_k² + θ_k²)                                              [rad]
//   run               the samples with t_k ≤ end_time_s
//   window i          starts at W_i = window_starts_s[i] (a perturbation time: 0, impact time, …)
//                     and ends at E_i = min(W_{i+1}, end_time_s), the last at E_i = end_time_s;
//                     it holds the samples with W_i ≤ t_k < E_i (the last window also
//                     t_k = end_time_s). A window that holds no sample (e.g. the run failed
//                     before the impact) has null metrics.
//   peak, RMS swing   max_k s_k and √(mean_k s_k²) over the window's samples (plain sample mean:
//                     the trace is uniformly sampled).
//   t_red(A)          swing-reduction time for a threshold A applied to a magnitude m_k (s_k, |δ_k|
//                     or |θ_k|): let j be the last sample of the window with m_j ≥ A; then
//                       t_red = t_{j+1} − W_i   (the first sample after it, "stays below" is m <
//                       A), t_red = 0               when m_k < A on the whole window;
//                     null ("never") when j is the window's last sample, or when the settle hold is
//                     not met: E_i − (W_i + t_red) < settle_hold_s (2 s: the swing must have stayed
//                     below A for at least 2 s when the window ends). Thresholds: A = 0.02 and
//                     0.05 rad on s, |δ| and |θ|, and A = 10 % of the window's peak swing on s
//                     (null when the peak is 0).
//   decay τ           envelope decay time constant of s over a window, s ≈ c·e^{−(t−W_i)/τ}:
//                     1. envelope peaks: interior samples with s_{k−1} < s_k ≥ s_{k+1} that are
//                        also the largest within ±peak_half_width_s (strictly larger than the
//                        earlier ones), which rejects ripple from noise and quantization;
//                     2. fitted peaks: from the largest peak on, up to (excluding) the first peak
//                        below decay_floor_fraction × the largest (so the ship-driven floor of
//                        the swing does not flatten the fit);
//                     3. least squares of ln s_peak vs t_peak, slope b; τ = −1/b.
//                     Null with fewer than 3 fitted peaks, or when the envelope does not decay:
//                     b·(t_last − t_first) > ln(1 − min_envelope_drop), i.e. the fitted envelope
//                     falls by less than 1 % over the fitted peaks (covers b ≥ 0 and the sampling
//                     jitter of a constant amplitude). A swing whose magnitude s has no peaks (a
//                     circular conical swing) has no τ by this method.
//   tracking error    e_k = ‖(ex_k, ey_k)‖ (crane frame) [m]: RMS and max over the run, and over
//                     the samples with t_k − t_0 ≥ 5 s ("after 5 s", the initial transient cut).
//   force             per axis, applied force u (after the force limit) [N], zero-order held: the
//                     command u_k of sample k acts on [t_k, t_{k+1}), and the held commands are
//                     those of the samples with t_k < end_time_s. A complete run of N + 1
//                     samples t_0 … t_N = end holds N commands, u_0 … u_{N−1}: the command
//                     computed at T_end acts on no interval and is not counted; so is the command
//                     of a sample where the run failed (a force or swing limit), while a run that
//                     fails inside an interval (a solver failure, end = its time) counts the
//                     command held over that part of it. Over the M held commands: RMS
//                     √(Σ u_k² / M) (the time RMS of the held force, the samples being uniform)
//                     and max |u_k|; chattering index = total variation of the held force per
//                     second of [t_0, end)
//                       Σ_{k=1}^{M−1} |u_k − u_{k−1}| / (end − t_0)                          [N/s]
//                     (a square wave of amplitude a, frequency f gives 4 a f). No held command
//                     (a run of one sample): null.
//   gains             final K* (last sample) and max K [N]; null when the controller has none.
#pragma once

#include <array>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace cranebench {

// Swing thresholds A of t_red [rad]; their names in ListMetrics are "0.02rad" and "0.05rad".
inline constexpr std::array<double, 2> kSwingThresholdsRad = {0.02, 0.05};
// t_red relative to the window's peak swing; named "10pct".
inline constexpr double kPeakFractionThreshold = 0.10;
// Tracking-error metrics "after 5 s" skip the samples with t − t_0 < this [s].
inline constexpr double kTrackingErrorSkipS = 5.0;

// One run's samples at the full rate (docs/design.md#outputs: metrics always at the full rate,
// never decimated). Every span except k_star_N and k_N must have time_s.size() elements; k_star_N
// and k_N are empty for controllers without adaptation.
struct MetricsInput {
  std::span<const double> time_s;              // strictly increasing
  std::span<const double> delta_rad;           // δ
  std::span<const double> theta_rad;           // θ
  std::span<const double> tracking_error_x_m;  // ex = x − x_d, crane frame
  std::span<const double> tracking_error_y_m;  // ey = y − y_d, crane frame
  std::span<const double> force_x_N;           // applied u_x
  std::span<const double> force_y_N;           // applied u_y
  std::span<const double> k_star_N;            // K*, or empty
  std::span<const double> k_N;                 // K, or empty
  std::vector<double> window_starts_s;  // strictly increasing perturbation times, e.g. {0, 50}
  double end_time_s = 0.0;              // end of the run = end of the last window
};

// Method knobs that do not appear in the metric names. Defaults as documented above.
struct MetricsOptions {
  double settle_hold_s = 2.0;          // t_red needs this long below A before the window ends
  double peak_half_width_s = 0.1;      // an envelope peak is the largest within ± this
  double decay_floor_fraction = 0.05;  // fit peaks down to this fraction of the largest
  double min_envelope_drop = 0.01;     // below this relative drop over the fit: "does not decay"

  // Throws ParameterError naming the field.
  void Validate() const;
};

struct WindowMetrics {
  double start_s = 0.0;  // W_i
  double end_s = 0.0;    // E_i
  std::optional<double> peak_swing_rad;
  std::optional<double> rms_swing_rad;
  std::optional<double> decay_time_constant_s;
  // Index j: threshold kSwingThresholdsRad[j].
  std::array<std::optional<double>, 2> t_red_swing_s;
  std::array<std::optional<double>, 2> t_red_delta_s;
  std::array<std::optional<double>, 2> t_red_theta_s;
  std::optional<double> t_red_peak_fraction_s;  // A = kPeakFractionThreshold × peak swing
};

struct RunMetrics {
  std::vector<WindowMetrics> windows;  // one per window start, in order
  std::optional<double> rms_tracking_error_m;
  std::optional<double> max_tracking_error_m;
  std::optional<double> rms_tracking_error_after_5s_m;
  std::optional<double> max_tracking_error_after_5s_m;
  std::optional<double> rms_ux_N;
  std::optional<double> rms_uy_N;
  std::optional<double> max_abs_ux_N;
  std::optional<double> max_abs_uy_N;
  std::optional<double> chattering_ux_N_per_s;
  std::optional<double> chattering_uy_N_per_s;
  std::optional<double> final_k_star_N;
  std::optional<double> max_k_N;
};

// Throws std::invalid_argument (ParameterError naming the field) on mismatched span lengths,
// times that are not strictly increasing or not finite, and invalid options. Ordinary data
// (no sample in a window, a swing that never settles, no adaptation) gives null metrics instead.
RunMetrics ComputeRunMetrics(const MetricsInput& input, const MetricsOptions& options = {});

struct NamedMetric {
  std::string name;
  std::optional<double> value;  // nullopt: "never" / not applicable, written as JSON null
};

// The metrics in a stable order with stable names (units as suffix). Per window i, prefix "w<i>."
// (the first '.' separates the window from the metric):
//   w<i>.start_s, w<i>.end_s, w<i>.peak_swing_rad, w<i>.rms_swing_rad,
//   w<i>.decay_time_constant_s,
//   w<i>.t_red_0.02rad_s, w<i>.t_red_0.05rad_s, w<i>.t_red_10pct_s,
//   w<i>.t_red_delta_0.02rad_s, w<i>.t_red_delta_0.05rad_s,
//   w<i>.t_red_theta_0.02rad_s, w<i>.t_red_theta_0.05rad_s,
// then for the whole run:
//   rms_tracking_error_m, max_tracking_error_m,
//   rms_tracking_error_after_5s_m, max_tracking_error_after_5s_m,
//   rms_ux_N, rms_uy_N, max_abs_ux_N, max_abs_uy_N,
//   chattering_ux_N_per_s, chattering_uy_N_per_s, final_k_star_N, max_k_N.
// The number of windows varies between scenarios (1 without an impact, 2 with one), so CSV
// writers take the union of the names over the runs.
std::vector<NamedMetric> ListMetrics(const RunMetrics& metrics);

// The fixed columns of metrics.csv, defined here (below every layer that needs them) because the
// sweep-file reader refuses an axis named like one: a run's leading columns (the metric names
// follow), then the point columns a sweep's file adds after the metrics (the axis names follow).
inline constexpr std::array<std::string_view, 8> kMetricsCsvRunColumns = {
    "scenario", "controller",     "gains", "status",
    "reason",   "failure_time_s", "steps", "rhs_evaluations"};
inline constexpr std::array<std::string_view, 3> kMetricsCsvPointColumns = {"point", "point_name",
                                                                            "base"};

// Whether `name` is the name of a metric of some run (ListMetrics, any window index).
bool IsMetricName(std::string_view name);

// "w<i>.": the prefix of window i's metric names.
inline std::string WindowPrefix(std::size_t i) {
  std::string p = "w";  // built by appends: GCC 12 warns falsely (-Wrestrict) on "w" + to_string
  p += std::to_string(i);
  p += '.';
  return p;
}

// "0.02rad", "0.05rad": the spelling of kSwingThresholdsRad[j] in metric names.
std::string ThresholdName(std::size_t j);

// The one table of metric names: calls visit(name, member) for every member of one window (prefix
// "w<i>."), in ListMetrics' order; `member` is a double (start_s, end_s) or an optional<double>,
// const or not as `Window` is. ListMetrics writes through it and the readers of metrics.json read
// through it, so the two directions cannot drift apart.
template <typename Window, typename Visit>
void VisitWindowMetrics(Window& w, const std::string& p, Visit&& visit) {
  visit(p + "start_s", w.start_s);
  visit(p + "end_s", w.end_s);
  visit(p + "peak_swing_rad", w.peak_swing_rad);
  visit(p + "rms_swing_rad", w.rms_swing_rad);
  visit(p + "decay_time_constant_s", w.decay_time_constant_s);
  for (std::size_t j = 0; j < kSwingThresholdsRad.size(); ++j) {
    visit(p + "t_red_" + ThresholdName(j) + "_s", w.t_red_swing_s[j]);
  }
  visit(p + "t_red_10pct_s", w.t_red_peak_fraction_s);
  for (std::size_t j = 0; j < kSwingThresholdsRad.size(); ++j) {
    visit(p + "t_red_delta_" + ThresholdName(j) + "_s", w.t_red_delta_s[j]);
  }
  for (std::size_t j = 0; j < kSwingThresholdsRad.size(); ++j) {
    visit(p + "t_red_theta_" + ThresholdName(j) + "_s", w.t_red_theta_s[j]);
  }
}

// The run-wide members, after the windows' (see VisitWindowMetrics).
template <typename Metrics, typename Visit>
void VisitRunWideMetrics(Metrics& m, Visit&& visit) {
  visit("rms_tracking_error_m", m.rms_tracking_error_m);
  visit("max_tracking_error_m", m.max_tracking_error_m);
  visit("rms_tracking_error_after_5s_m", m.rms_tracking_error_after_5s_m);
  visit("max_tracking_error_after_5s_m", m.max_tracking_error_after_5s_m);
  visit("rms_ux_N", m.rms_ux_N);
  visit("rms_uy_N", m.rms_uy_N);
  visit("max_abs_ux_N", m.max_abs_ux_N);
  visit("max_abs_uy_N", m.max_abs_uy_N);
  visit("chattering_ux_N_per_s", m.chattering_ux_N_per_s);
  visit("chattering_uy_N_per_s", m.chattering_uy_N_per_s);
  visit("final_k_star_N", m.final_k_star_N);
  visit("max_k_N", m.max_k_N);
}

// Every window's members, then the run-wide ones.
template <typename Metrics, typename Visit>
void VisitMetrics(Metrics& m, Visit&& visit) {
  for (std::size_t i = 0; i < m.windows.size(); ++i) {
    VisitWindowMetrics(m.windows[i], WindowPrefix(i), visit);
  }
  VisitRunWideMetrics(m, visit);
}

// Building blocks, exposed for reuse and tests. Each takes the samples of ONE window (or run),
// throws ParameterError when the spans differ in length or time_s is not strictly increasing.

// t_red(A) of a non-negative magnitude (s, |δ| or |θ|) over the window [window_start_s,
// window_end_s) whose samples are given, as defined above.
std::optional<double> SwingReductionTime(std::span<const double> time_s,
                                         std::span<const double> magnitude, double window_start_s,
                                         double window_end_s, double threshold,
                                         double settle_hold_s);

// Σ|u_{k+1} − u_k| / (t_last − t_first); null with fewer than 2 samples.
std::optional<double> TotalVariationPerSecond(std::span<const double> time_s,
                                              std::span<const double> signal);

}  // namespace cranebench
