// Known-answer tests of the per-run metrics (docs/design.md#metrics): decaying and constant
// sinusoids with analytically known threshold crossings and decay, square waves with known total
// variation, piecewise signals with known RMS / max, window independence, and the bad-input
// messages.
#include "core/metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace cranebench {
namespace {

constexpr double kDt = 1e-3;  // the 1 kHz full rate of a run

// Owns the signals a MetricsInput points into.
struct Trace {
  std::vector<double> t, delta, theta, ex, ey, ux, uy, k_star, k;
  std::vector<double> window_starts{0.0};
  double end_time_s = 0.0;

  // Samples t_k = k·dt for k = 0..N with N·dt = duration; all signals zero.
  explicit Trace(double duration_s) {
    const auto n = static_cast<std::size_t>(std::lround(duration_s / kDt));
    for (std::size_t i = 0; i <= n; ++i) t.push_back(static_cast<double>(i) * kDt);
    for (auto* v : {&delta, &theta, &ex, &ey, &ux, &uy}) v->assign(t.size(), 0.0);
    end_time_s = t.back();
  }

  MetricsInput Input() const {
    MetricsInput in;
    in.time_s = t;
    in.delta_rad = delta;
    in.theta_rad = theta;
    in.tracking_error_x_m = ex;
    in.tracking_error_y_m = ey;
    in.force_x_N = ux;
    in.force_y_N = uy;
    in.k_star_N = k_star;
    in.k_N = k;
    in.window_starts_s = window_starts;
    in.end_time_s = end_time_s;
    return in;
  }
};

// Signed swing a·e^{−(t−t0)/τ}·sin(ω(t−t0)) for t ≥ t0 (0 before), and its analytic peaks and
// last threshold crossing. Peaks of |·| lie at ω(t−t0) = atan(ωτ) + nπ with values
// a·e^{−(t−t0)/τ}·ωτ/√(1+ω²τ²): an exact geometric sequence.
struct DecayingSine {
  double amplitude, tau_s, omega_rad_s, start_s = 0.0;

  double operator()(double t) const {
    if (t < start_s) return 0.0;
    const double u = t - start_s;
    return amplitude * std::exp(-u / tau_s) * std::sin(omega_rad_s * u);
  }
  double PeakTime(int n) const {
    return start_s + (std::atan(omega_rad_s * tau_s) + n * std::numbers::pi) / omega_rad_s;
  }
  double Magnitude(double t) const { return std::abs((*this)(t)); }

  // Last time the magnitude equals a (descending): on the flank after the last peak ≥ a, by
  // bisection of the continuous function to 1e-12 s.
  double LastCrossing(double a) const {
    int n = 0;
    while (Magnitude(PeakTime(n + 1)) >= a) ++n;
    double lo = PeakTime(n);
    double hi = start_s + (n + 1) * std::numbers::pi / omega_rad_s;  // next zero
    while (hi - lo > 1e-12) {
      const double mid = 0.5 * (lo + hi);
      (Magnitude(mid) >= a ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  }
};

TEST(Metrics, DecayingSineReductionTimesMatchTheLastCrossing) {
  // Planar swing along a direction α from the δ axis: s = |a e^{−t/τ} sin ωt|, |δ| = s cos α.
  const DecayingSine swing{0.4, 3.0, 5.5};
  const double alpha = 0.6;
  Trace trace(30.0);
  for (std::size_t k = 0; k < trace.t.size(); ++k) {
    trace.delta[k] = swing(trace.t[k]) * std::cos(alpha);
    trace.theta[k] = swing(trace.t[k]) * std::sin(alpha);
  }
  const RunMetrics m = ComputeRunMetrics(trace.Input());
  ASSERT_EQ(m.windows.size(), 1u);
  const WindowMetrics& w = m.windows[0];

  // Sampled peak vs analytic first peak: at 1 kHz the sample misses the crest by ≤ 0.5 ms,
  // a relative error ≤ (5.5·0.5e-3)²/2 ≈ 4e-6.
  const double analytic_peak = swing.Magnitude(swing.PeakTime(0));
  ASSERT_TRUE(w.peak_swing_rad.has_value());
  EXPECT_NEAR(*w.peak_swing_rad, analytic_peak, 1e-5 * analytic_peak);

  // t_red is the first sample after the last crossing: within one sample period of it.
  for (std::size_t j = 0; j < kSwingThresholdsRad.size(); ++j) {
    const double a = kSwingThresholdsRad[j];
    ASSERT_TRUE(w.t_red_swing_s[j].has_value()) << a;
    EXPECT_NEAR(*w.t_red_swing_s[j], swing.LastCrossing(a), kDt) << a;
    const DecayingSine delta{swing.amplitude * std::cos(alpha), swing.tau_s, swing.omega_rad_s};
    const DecayingSine theta{swing.amplitude * std::sin(alpha), swing.tau_s, swing.omega_rad_s};
    ASSERT_TRUE(w.t_red_delta_s[j].has_value()) << a;
    EXPECT_NEAR(*w.t_red_delta_s[j], delta.LastCrossing(a), kDt) << a;
    ASSERT_TRUE(w.t_red_theta_s[j].has_value()) << a;
    EXPECT_NEAR(*w.t_red_theta_s[j], theta.LastCrossing(a), kDt) << a;
  }
  ASSERT_TRUE(w.t_red_peak_fraction_s.has_value());
  EXPECT_NEAR(*w.t_red_peak_fraction_s, swing.LastCrossing(0.1 * *w.peak_swing_rad), kDt);

  // The fitted peaks are an exact geometric sequence up to the ≤ 4e-6 sampling error of each
  // crest, so τ comes out far better than 0.1 %.
  ASSERT_TRUE(w.decay_time_constant_s.has_value());
  EXPECT_NEAR(*w.decay_time_constant_s, swing.tau_s, 1e-3 * swing.tau_s);
}

TEST(Metrics, DecayFitIgnoresSmallFastRipple) {
  // 97 Hz ripple of 2e-4 rad (sensor-like) on a decaying swing: the ±0.1 s peak rule rejects the
  // ripple's own maxima; what remains perturbs each fitted peak (≥ 0.0195 rad) by ≤ 1 %, which
  // spread over ~16 peaks spanning 9 s moves τ by well under 3 %.
  const DecayingSine swing{0.4, 3.0, 5.5};
  Trace trace(30.0);
  for (std::size_t k = 0; k < trace.t.size(); ++k) {
    trace.delta[k] =
        swing(trace.t[k]) + 2e-4 * std::sin(2.0 * std::numbers::pi * 97.0 * trace.t[k]);
  }
  const RunMetrics m = ComputeRunMetrics(trace.Input());
  ASSERT_TRUE(m.windows[0].decay_time_constant_s.has_value());
  EXPECT_NEAR(*m.windows[0].decay_time_constant_s, swing.tau_s, 0.03 * swing.tau_s);
}

TEST(Metrics, ConstantAmplitudeSwingNeverSettlesAndDoesNotDecay) {
  Trace trace(20.0);
  for (std::size_t k = 0; k < trace.t.size(); ++k)
    trace.delta[k] = 0.1 * std::sin(5.5 * trace.t[k]);
  const WindowMetrics w = ComputeRunMetrics(trace.Input()).windows.at(0);
  for (std::size_t j = 0; j < kSwingThresholdsRad.size(); ++j) {
    EXPECT_FALSE(w.t_red_swing_s[j].has_value());
    EXPECT_FALSE(w.t_red_delta_s[j].has_value());
    // θ ≡ 0 is below every threshold in the whole 20 s window: reduced at once.
    ASSERT_TRUE(w.t_red_theta_s[j].has_value());
    EXPECT_EQ(*w.t_red_theta_s[j], 0.0);
  }
  EXPECT_FALSE(w.t_red_peak_fraction_s.has_value());
  EXPECT_FALSE(w.decay_time_constant_s.has_value());
  // RMS of a sine is amplitude/√2; the 20 s window is not a whole number of periods, and the
  // partial period shifts the mean of sin² by ≤ 1/(2·ω·20 s) ≈ 0.5 %.
  ASSERT_TRUE(w.rms_swing_rad.has_value());
  EXPECT_NEAR(*w.rms_swing_rad, 0.1 / std::sqrt(2.0), 0.005 * 0.1);
}

TEST(Metrics, GrowingSwingDoesNotDecay) {
  const DecayingSine swing{0.01, -10.0, 5.5};  // τ < 0: the envelope grows
  Trace trace(20.0);
  for (std::size_t k = 0; k < trace.t.size(); ++k) trace.theta[k] = swing(trace.t[k]);
  EXPECT_FALSE(ComputeRunMetrics(trace.Input()).windows[0].decay_time_constant_s.has_value());
}

TEST(Metrics, SettlingLessThanTheHoldBeforeTheWindowEndIsNever) {
  const DecayingSine swing{0.5, 2.7, 5.5};
  const double crossing_002 = swing.LastCrossing(0.02);
  const double crossing_005 = swing.LastCrossing(0.05);
  // The setup this test relies on: in a 10 s window 0.02 rad is reached < 2 s before the end,
  // 0.05 rad more than 2 s before it.
  ASSERT_LT(10.0 - crossing_002, 2.0 - 0.1);
  ASSERT_GT(10.0 - crossing_005, 2.0 + 0.1);

  Trace trace(10.0);
  for (std::size_t k = 0; k < trace.t.size(); ++k) trace.delta[k] = swing(trace.t[k]);
  const WindowMetrics w = ComputeRunMetrics(trace.Input()).windows.at(0);
  EXPECT_FALSE(w.t_red_swing_s[0].has_value());
  ASSERT_TRUE(w.t_red_swing_s[1].has_value());
  EXPECT_NEAR(*w.t_red_swing_s[1], crossing_005, kDt);  // first sample after the crossing

  // The same swing observed for longer meets the hold.
  Trace longer(crossing_002 + 2.1);
  for (std::size_t k = 0; k < longer.t.size(); ++k) longer.delta[k] = swing(longer.t[k]);
  const WindowMetrics wl = ComputeRunMetrics(longer.Input()).windows.at(0);
  ASSERT_TRUE(wl.t_red_swing_s[0].has_value());
  EXPECT_NEAR(*wl.t_red_swing_s[0], crossing_002, kDt);
}

TEST(Metrics, ReductionTimeDefinitionOnSampleTimes) {
  // Samples 1 s apart; exactly A counts as "not below": t_red is the sample after it.
  const std::vector<double> t{0, 1, 2, 3, 4, 5, 6};
  const std::vector<double> m{0.5, 0.3, 0.02, 0.01, 0.0, 0.01, 0.0};
  EXPECT_EQ(SwingReductionTime(t, m, 0.0, 7.0, 0.02, 2.0), 3.0);
  // The window end is 7 s, so settling at 3 s holds 4 s: a 4 s hold passes, 4.5 s does not.
  EXPECT_EQ(SwingReductionTime(t, m, 0.0, 7.0, 0.02, 4.0), 3.0);
  EXPECT_EQ(SwingReductionTime(t, m, 0.0, 7.0, 0.02, 4.5), std::nullopt);
  // Still above at the last sample: never.
  const std::vector<double> rising{0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.1};
  EXPECT_EQ(SwingReductionTime(t, rising, 0.0, 7.0, 0.02, 0.0), std::nullopt);
  // Below throughout: 0, if the window is at least the hold long.
  const std::vector<double> quiet(7, 0.001);
  EXPECT_EQ(SwingReductionTime(t, quiet, 0.0, 7.0, 0.02, 2.0), 0.0);
  EXPECT_EQ(SwingReductionTime(t, quiet, 0.0, 1.5, 0.02, 2.0), std::nullopt);
  // Times are measured from the window start, not from the first sample.
  const std::vector<double> shifted{10, 11, 12, 13};
  const std::vector<double> shifted_m{0.1, 0.1, 0.0, 0.0};
  EXPECT_EQ(SwingReductionTime(shifted, shifted_m, 9.5, 20.0, 0.02, 2.0), 2.5);
  EXPECT_EQ(SwingReductionTime({}, {}, 0.0, 10.0, 0.02, 2.0), std::nullopt);
}

TEST(Metrics, SquareWaveChatteringIsFourAmplitudeFrequency) {
  // u = ±a switching every half period 1/(2f). The held force on [0, 10 s) has 2f·10 = 100 half
  // periods and 99 jumps of 2a between them: 4af · 99/100. (The sample at t = 10 s starts a new
  // half period, but its command is held over no interval of the run: not counted.)
  const double a = 3.0, f = 5.0;
  Trace trace(10.0);
  const auto half_period_samples = static_cast<std::size_t>(std::lround(1.0 / (2.0 * f * kDt)));
  for (std::size_t k = 0; k < trace.t.size(); ++k) {
    trace.ux[k] = (k / half_period_samples) % 2 == 0 ? a : -a;
    trace.uy[k] = -2.0;
  }
  const RunMetrics m = ComputeRunMetrics(trace.Input());
  // Exact sums of ±2a over exactly 10 s of samples: only rounding of the times remains.
  ASSERT_TRUE(m.chattering_ux_N_per_s.has_value());
  EXPECT_NEAR(*m.chattering_ux_N_per_s, 4.0 * a * f * 99.0 / 100.0, 1e-9);
  EXPECT_EQ(m.chattering_uy_N_per_s, 0.0);
  EXPECT_NEAR(m.rms_ux_N.value(), a, 1e-12);  // |u| = a at every sample
  EXPECT_EQ(m.max_abs_ux_N, a);
  EXPECT_NEAR(m.rms_uy_N.value(), 2.0, 1e-12);  // constant: RMS = |value|
  EXPECT_EQ(m.max_abs_uy_N, 2.0);
  EXPECT_NEAR(TotalVariationPerSecond(trace.t, trace.ux).value(), 4.0 * a * f, 1e-9);
  EXPECT_EQ(TotalVariationPerSecond(std::vector<double>{1.0}, std::vector<double>{2.0}),
            std::nullopt);
}

TEST(Metrics, TheCommandAtTheLastSampleIsNotCountedInTheForceMetrics) {
  // N = 4 intervals, N + 1 = 5 samples: the commands u_0 … u_3 are held over [t_k, t_{k+1}); u_4,
  // computed at the end, acts on nothing, however large.
  Trace trace(4e-3);
  ASSERT_EQ(trace.t.size(), 5u);
  trace.ux = {1.0, -1.0, 1.0, -1.0, 1000.0};
  trace.uy = {2.0, 2.0, 2.0, 2.0, -1000.0};
  const RunMetrics m = ComputeRunMetrics(trace.Input());
  EXPECT_DOUBLE_EQ(m.rms_ux_N.value(), 1.0);
  EXPECT_DOUBLE_EQ(m.max_abs_ux_N.value(), 1.0);
  EXPECT_DOUBLE_EQ(m.rms_uy_N.value(), 2.0);
  EXPECT_DOUBLE_EQ(m.max_abs_uy_N.value(), 2.0);
  // Three jumps of 2 N in the held force over the run's 4 ms.
  EXPECT_NEAR(m.chattering_ux_N_per_s.value(), 6.0 / 4e-3, 1e-6);
  EXPECT_EQ(m.chattering_uy_N_per_s, 0.0);
  // A run that failed at a sample (a force or swing limit: the sample is recorded, its command
  // never acts): the same rule, over [t_0, t_3).
  Trace limit(3e-3);
  limit.ux = {1.0, -1.0, 1.0, 1000.0};
  const RunMetrics at_limit = ComputeRunMetrics(limit.Input());
  EXPECT_DOUBLE_EQ(at_limit.max_abs_ux_N.value(), 1.0);
  EXPECT_NEAR(at_limit.chattering_ux_N_per_s.value(), 4.0 / 3e-3, 1e-6);
  // A run that failed inside an interval (a solver failure at 3.5 ms): the command of the sample
  // at 3 ms was held until then and counts, over [t_0, 3.5 ms).
  Trace solver(3e-3);
  solver.ux = {1.0, -1.0, 1.0, 5.0};
  solver.end_time_s = 3.5e-3;
  const RunMetrics failed = ComputeRunMetrics(solver.Input());
  EXPECT_DOUBLE_EQ(failed.max_abs_ux_N.value(), 5.0);
  EXPECT_NEAR(failed.chattering_ux_N_per_s.value(), (2.0 + 2.0 + 4.0) / 3.5e-3, 1e-6);
  // One sample holds no command.
  Trace single(0.0);
  ASSERT_EQ(single.t.size(), 1u);
  const RunMetrics one = ComputeRunMetrics(single.Input());
  EXPECT_EQ(one.rms_ux_N, std::nullopt);
  EXPECT_EQ(one.max_abs_ux_N, std::nullopt);
  EXPECT_EQ(one.chattering_ux_N_per_s, std::nullopt);
}

TEST(Metrics, TwoWindowsAreEvaluatedIndependently) {
  // Initial swing from t = 0, a second excitation (impact) at 50 s. Without windowing the
  // impact would keep window 0 from ever settling.
  const DecayingSine first{0.3, 2.0, 5.5, 0.0};
  const DecayingSine impact{0.15, 4.0, 5.0, 50.0};
  Trace trace(100.0);
  trace.window_starts = {0.0, 50.0};
  for (std::size_t k = 0; k < trace.t.size(); ++k) {
    const double t = trace.t[k];
    trace.delta[k] = t < 50.0 ? first(t) : impact(t);
    trace.theta[k] = 0.5 * trace.delta[k];
  }
  const RunMetrics m = ComputeRunMetrics(trace.Input());
  ASSERT_EQ(m.windows.size(), 2u);
  const double scale = std::hypot(1.0, 0.5);  // s = |δ|·√(1 + 0.5²)
  const DecayingSine swings[2] = {
      {first.amplitude * scale, first.tau_s, first.omega_rad_s, 0.0},
      {impact.amplitude * scale, impact.tau_s, impact.omega_rad_s, 50.0}};
  const double ends[2] = {50.0, 100.0};
  for (std::size_t i = 0; i < 2; ++i) {
    const WindowMetrics& w = m.windows[i];
    const DecayingSine& s = swings[i];
    EXPECT_EQ(w.start_s, s.start_s);
    EXPECT_EQ(w.end_s, ends[i]);
    // Sampled crest vs analytic crest, ≤ (ω·0.5 ms)²/2 ≈ 4e-6 relative.
    EXPECT_NEAR(w.peak_swing_rad.value(), s.Magnitude(s.PeakTime(0)), 1e-5 * s.amplitude);
    for (std::size_t j = 0; j < kSwingThresholdsRad.size(); ++j) {
      const double a = kSwingThresholdsRad[j];
      ASSERT_TRUE(w.t_red_swing_s[j].has_value()) << i << " " << a;
      // Measured from the window start, within one sample of the analytic last crossing.
      EXPECT_NEAR(*w.t_red_swing_s[j], s.LastCrossing(a) - s.start_s, kDt) << i << " " << a;
    }
    // Exact geometric peaks (see DecayingSineReductionTimesMatchTheLastCrossing).
    EXPECT_NEAR(w.decay_time_constant_s.value(), s.tau_s, 1e-3 * s.tau_s) << i;
  }
  // The windows really are separate: window 1 holds no sample before 50 s.
  EXPECT_LT(m.windows[1].peak_swing_rad.value(), m.windows[0].peak_swing_rad.value());
}

TEST(Metrics, TrackingErrorForceAndGainKnownValues) {
  // e = ‖(0.3, 0.4)‖ = 0.5 m for t < 5 s, then ex = 0.02 sin(2πt), ey = 0: over the remaining
  // 15 s (15 whole periods, endpoint sample at a zero) RMS = 0.02/√2·√(15000/15001).
  Trace trace(20.0);
  std::size_t n_before = 0;
  for (std::size_t k = 0; k < trace.t.size(); ++k) {
    const double t = trace.t[k];
    if (t < 5.0) {
      trace.ex[k] = 0.3;
      trace.ey[k] = -0.4;
      ++n_before;
    } else {
      trace.ex[k] = 0.02 * std::sin(2.0 * std::numbers::pi * t);
    }
    trace.ux[k] = 10.0 * std::sin(2.0 * std::numbers::pi * t);
    trace.k_star.push_back(1.0 + 0.1 * t);
    trace.k.push_back(t < 7.0 ? 2.0 + t : 3.0);
  }
  ASSERT_EQ(n_before, 5000u);
  const RunMetrics m = ComputeRunMetrics(trace.Input());
  const double n_all = static_cast<double>(trace.t.size());
  const double n_after = n_all - 5000.0;
  const double mean_sq_after = 0.02 * 0.02 / 2.0 * (n_after - 1.0) / n_after;
  // Sample sums of sin² over whole periods are exact to rounding (≈ 1e-15 relative).
  EXPECT_NEAR(m.rms_tracking_error_after_5s_m.value(), std::sqrt(mean_sq_after), 1e-12);
  EXPECT_NEAR(m.max_tracking_error_after_5s_m.value(), 0.02, 1e-12);  // crest sampled at t = k+¼
  EXPECT_NEAR(m.rms_tracking_error_m.value(),
              std::sqrt((5000.0 * 0.25 + n_after * mean_sq_after) / n_all), 1e-12);
  EXPECT_NEAR(m.max_tracking_error_m.value(), 0.5, 1e-15);
  // The held force is 20 whole periods of a 10 N sine (the final zero sample, held over no
  // interval, is not counted): RMS 10/√2 exactly.
  EXPECT_NEAR(m.rms_ux_N.value(), 10.0 / std::sqrt(2.0), 1e-10);
  EXPECT_NEAR(m.max_abs_ux_N.value(), 10.0, 1e-12);
  // TV of a sine is 4·amplitude per period, 800 N over the 20 s (the 1 kHz sampling hits the
  // crests exactly), less the step to the unheld last sample, 10 sin(2π·1 ms).
  EXPECT_NEAR(m.chattering_ux_N_per_s.value(),
              (800.0 - 10.0 * std::sin(2.0 * std::numbers::pi * 1e-3)) / 20.0, 1e-9);
  EXPECT_EQ(m.rms_uy_N, 0.0);
  EXPECT_NEAR(m.final_k_star_N.value(), 3.0, 1e-12);   // 1 + 0.1·20
  EXPECT_NEAR(m.max_k_N.value(), 2.0 + 6.999, 1e-12);  // last sample before 7 s
}

TEST(Metrics, NoAdaptationGivesNullGains) {
  Trace trace(1.0);
  const RunMetrics m = ComputeRunMetrics(trace.Input());
  EXPECT_FALSE(m.final_k_star_N.has_value());
  EXPECT_FALSE(m.max_k_N.has_value());
  // Only 1 s of run: nothing is left after 5 s.
  EXPECT_FALSE(m.rms_tracking_error_after_5s_m.has_value());
  EXPECT_EQ(m.rms_tracking_error_m, 0.0);
}

TEST(Metrics, WindowAfterTheEndOfAFailedRunIsNull) {
  // The run failed at 30 s, before the impact at 50 s.
  Trace trace(30.0);
  trace.window_starts = {0.0, 50.0};
  for (std::size_t k = 0; k < trace.t.size(); ++k) trace.delta[k] = 0.1;
  const RunMetrics m = ComputeRunMetrics(trace.Input());
  ASSERT_EQ(m.windows.size(), 2u);
  EXPECT_EQ(m.windows[0].end_s, 30.0);  // clipped to the run
  EXPECT_EQ(m.windows[0].peak_swing_rad, 0.1);
  const WindowMetrics& w1 = m.windows[1];
  EXPECT_FALSE(w1.peak_swing_rad.has_value());
  EXPECT_FALSE(w1.rms_swing_rad.has_value());
  EXPECT_FALSE(w1.decay_time_constant_s.has_value());
  EXPECT_FALSE(w1.t_red_swing_s[0].has_value());
  EXPECT_FALSE(w1.t_red_peak_fraction_s.has_value());
}

TEST(Metrics, SamplesAfterTheEndTimeAreIgnored) {
  Trace trace(10.0);
  for (std::size_t k = 0; k < trace.t.size(); ++k) trace.ux[k] = trace.t[k] > 8.0 ? 100.0 : 1.0;
  trace.end_time_s = 8.0;
  const RunMetrics m = ComputeRunMetrics(trace.Input());
  EXPECT_EQ(m.max_abs_ux_N, 1.0);
  EXPECT_EQ(m.windows[0].end_s, 8.0);
}

TEST(Metrics, ListMetricsHasStableOrderedNames) {
  Trace trace(60.0);
  trace.window_starts = {0.0, 50.0};
  const std::vector<NamedMetric> list = ListMetrics(ComputeRunMetrics(trace.Input()));
  const std::vector<std::string> window_names = {
      "start_s",
      "end_s",
      "peak_swing_rad",
      "rms_swing_rad",
      "decay_time_constant_s",
      "t_red_0.02rad_s",
      "t_red_0.05rad_s",
      "t_red_10pct_s",
      "t_red_delta_0.02rad_s",
      "t_red_delta_0.05rad_s",
      "t_red_theta_0.02rad_s",
      "t_red_theta_0.05rad_s",
  };
  std::vector<std::string> expected;
  for (const char* prefix : {"w0.", "w1."}) {
    for (const std::string& name : window_names) expected.push_back(prefix + name);
  }
  for (const char* name :
       {"rms_tracking_error_m", "max_tracking_error_m", "rms_tracking_error_after_5s_m",
        "max_tracking_error_after_5s_m", "rms_ux_N", "rms_uy_N", "max_abs_ux_N", "max_abs_uy_N",
        "chattering_ux_N_per_s", "chattering_uy_N_per_s", "final_k_star_N", "max_k_N"}) {
    expected.push_back(name);
  }
  ASSERT_EQ(list.size(), expected.size());
  for (std::size_t i = 0; i < list.size(); ++i) EXPECT_EQ(list[i].name, expected[i]) << i;

  // Values: zero swing settles at once (t_red = 0), has no 10 % threshold and no decay; no gains.
  const auto value = [&](const std::string& name) {
    for (const NamedMetric& nm : list) {
      if (nm.name == name) return nm.value;
    }
    ADD_FAILURE() << "missing " << name;
    return std::optional<double>();
  };
  EXPECT_EQ(value("w1.start_s"), 50.0);
  EXPECT_EQ(value("w1.end_s"), 60.0);
  EXPECT_EQ(value("w0.t_red_0.02rad_s"), 0.0);
  EXPECT_EQ(value("w0.t_red_10pct_s"), std::nullopt);
  EXPECT_EQ(value("w0.decay_time_constant_s"), std::nullopt);
  EXPECT_EQ(value("max_k_N"), std::nullopt);
}

template <typename F>
std::string ErrorMessage(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "<no std::invalid_argument thrown>";
}

TEST(Metrics, MismatchedLengthsThrowNamingTheSignal) {
  Trace trace(0.003);  // 4 samples
  trace.theta.pop_back();
  EXPECT_EQ(ErrorMessage([&] { ComputeRunMetrics(trace.Input()); }),
            "theta_rad: has 3 samples, time_s has 4");
  Trace gains(0.003);
  gains.k = {1.0, 2.0};
  EXPECT_EQ(ErrorMessage([&] { ComputeRunMetrics(gains.Input()); }),
            "k_N: has 2 samples, time_s has 4");
}

TEST(Metrics, UnsortedTimesThrow) {
  Trace trace(0.003);
  trace.t[2] = trace.t[1];
  EXPECT_EQ(ErrorMessage([&] { ComputeRunMetrics(trace.Input()); }),
            "time_s: is not strictly increasing at index 2 (0.001000 then 0.001000)");
  Trace windows(0.003);
  windows.window_starts = {50.0, 0.0};
  EXPECT_EQ(ErrorMessage([&] { ComputeRunMetrics(windows.Input()); }),
            "window_starts_s: is not strictly increasing at index 1 (50.000000 then 0.000000)");
  Trace end(0.003);
  end.end_time_s = std::nan("");
  EXPECT_EQ(ErrorMessage([&] { ComputeRunMetrics(end.Input()); }), "end_time_s: is not finite");
  const std::vector<double> t{0.0, 2.0, 1.0};
  EXPECT_EQ(ErrorMessage([&] { TotalVariationPerSecond(t, t); }),
            "time_s: is not strictly increasing at index 2 (2.000000 then 1.000000)");
}

TEST(Metrics, InvalidOptionsThrowNamingTheField) {
  Trace trace(0.003);
  MetricsOptions options;
  options.decay_floor_fraction = 1.5;
  EXPECT_EQ(ErrorMessage([&] { ComputeRunMetrics(trace.Input(), options); }),
            "decay_floor_fraction: must be in (0, 1), got 1.500000");
  options = {};
  options.settle_hold_s = -1.0;
  EXPECT_EQ(ErrorMessage([&] { ComputeRunMetrics(trace.Input(), options); }),
            "settle_hold_s: must be finite and >= 0, got -1.000000");
}

}  // namespace
}  // namespace cranebench
