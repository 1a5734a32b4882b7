// shaped-pd's design (laws/shaped_pd/shaper.hpp) against what it claims: the textbook impulse
// sequences, zero residual vibration at the design mode by the formula and by simulating the linear
// damped pendulum (continuous time, and the sampled realisation on the exact ZOH pendulum), EI's
// tolerance and insensitivity, ZVD's flatness, the staircase and the lag of a shaped reference.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <vector>

#include "shaper.hpp"

namespace cranebench::shaped_pd {
namespace {

constexpr double kPi = std::numbers::pi;

ImpulseSequence Design(ShaperKind kind, double wn, double zeta, double v = 0.05) {
  ImpulseSequence s;
  const char* why = nullptr;
  EXPECT_TRUE(DesignShaper(kind, Mode{wn, zeta}, v, &s, &why)) << why;
  return s;
}

SampledShaper Sampled(const ImpulseSequence& s, ShaperKind kind, double wn, double zeta,
                      double ts) {
  SampledShaper d;
  const char* why = nullptr;
  EXPECT_TRUE(ShapeSampled(s, kind, Mode{wn, zeta}, ts, &d, &why)) << why;
  return d;
}

double Sum(const ImpulseSequence& s) {
  double sum = 0.0;
  for (int i = 0; i < s.count; ++i) sum += s.amplitude[i];
  return sum;
}

// 1. The impulse sequences, for several ω and ζ (ζ = 0 included), against the formulas written
// out here again.
TEST(Shaper, ImpulsesAreTheTextbookOnes) {
  for (double wn : {0.5, 5.537, 40.0}) {
    for (double zeta : {0.0, 0.02, 0.1, 0.2}) {
      const double wd = wn * std::sqrt(1.0 - zeta * zeta);
      const double k = std::exp(-zeta * kPi / std::sqrt(1.0 - zeta * zeta));
      const ImpulseSequence zv = Design(ShaperKind::kZv, wn, zeta);
      ASSERT_EQ(zv.count, 2);
      EXPECT_NEAR(zv.amplitude[0], 1.0 / (1.0 + k), 1e-15);
      EXPECT_NEAR(zv.amplitude[1], k / (1.0 + k), 1e-15);
      EXPECT_EQ(zv.time_s[0], 0.0);
      EXPECT_NEAR(zv.time_s[1], kPi / wd, 1e-14 * kPi / wd);
      EXPECT_NEAR(Sum(zv), 1.0, 1e-15);

      const ImpulseSequence zvd = Design(ShaperKind::kZvd, wn, zeta);
      ASSERT_EQ(zvd.count, 3);
      const double n = (1.0 + k) * (1.0 + k);
      EXPECT_NEAR(zvd.amplitude[0], 1.0 / n, 1e-15);
      EXPECT_NEAR(zvd.amplitude[1], 2.0 * k / n, 1e-15);
      EXPECT_NEAR(zvd.amplitude[2], k * k / n, 1e-15);
      EXPECT_EQ(zvd.time_s[0], 0.0);
      EXPECT_NEAR(zvd.time_s[1], kPi / wd, 1e-14 * kPi / wd);
      EXPECT_NEAR(zvd.time_s[2], 2.0 * kPi / wd, 1e-14 * kPi / wd);
      EXPECT_NEAR(Sum(zvd), 1.0, 1e-15);

      for (double v : {0.01, 0.05, 0.15}) {
        const ImpulseSequence ei = Design(ShaperKind::kEi, wn, zeta, v);
        ASSERT_EQ(ei.count, 3);
        EXPECT_NEAR(Sum(ei), 1.0, 1e-15);
        EXPECT_EQ(ei.time_s[0], 0.0);
        EXPECT_NEAR(ei.time_s[2], 2.0 * kPi / wd, 1e-14 * kPi / wd);
        if (zeta == 0.0) {
          EXPECT_DOUBLE_EQ(ei.amplitude[0], (1.0 + v) / 4.0);
          EXPECT_DOUBLE_EQ(ei.amplitude[1], (1.0 - v) / 2.0);
          EXPECT_DOUBLE_EQ(ei.amplitude[2], (1.0 + v) / 4.0);
          EXPECT_DOUBLE_EQ(ei.time_s[1], kPi / wn);
        }
      }
    }
  }
  // None: the unit impulse.
  const ImpulseSequence none = Design(ShaperKind::kNone, 5.0, 0.0);
  EXPECT_EQ(none.count, 1);
  EXPECT_EQ(none.amplitude[0], 1.0);
}

TEST(Shaper, RefusesWhatItCannotDesign) {
  ImpulseSequence s;
  const char* why = nullptr;
  EXPECT_FALSE(DesignShaper(ShaperKind::kZv, Mode{0.0, 0.0}, 0.05, &s, &why));
  EXPECT_FALSE(DesignShaper(ShaperKind::kZvd, Mode{5.0, 1.0}, 0.05, &s, &why));
  EXPECT_FALSE(DesignShaper(ShaperKind::kEi, Mode{5.0, 0.0}, 1.0, &s, &why));
  EXPECT_FALSE(DesignShaper(ShaperKind::kEi, Mode{5.0, 0.21}, 0.05, &s, &why));
  EXPECT_STREQ(why, "EI for a damped mode is a curve fit, accepted for ζ ≤ 0.2");
  EXPECT_FALSE(DesignShaper(ShaperKind::kEi, Mode{5.0, 0.1}, 0.2, &s, &why));
  // Undamped, EI is exact for any V in (0, 1).
  EXPECT_TRUE(DesignShaper(ShaperKind::kEi, Mode{5.0, 0.0}, 0.5, &s, &why));
  // Impulses closer than 4 samples.
  const ImpulseSequence zv = Design(ShaperKind::kZv, 100.0, 0.0);  // π/100 = 31 ms
  SampledShaper d;
  EXPECT_TRUE(ShapeSampled(zv, ShaperKind::kZv, Mode{100.0, 0.0}, 7e-3, &d, &why));
  EXPECT_FALSE(ShapeSampled(zv, ShaperKind::kZv, Mode{100.0, 0.0}, 8e-3, &d, &why));
}

// The percentage-vibration formula is |S(p)| e^{−ζω t_N}: two independent expressions of it.
TEST(Shaper, ResidualVibrationIsTheTransferAtThePole) {
  for (double zeta : {0.0, 0.05, 0.2}) {
    const ImpulseSequence ei = Design(ShaperKind::kEi, 5.0, zeta, 0.1);
    for (double w : {2.0, 4.5, 5.0, 7.0}) {
      const std::complex<double> p(-zeta * w, w * std::sqrt(1.0 - zeta * zeta));
      EXPECT_NEAR(ResidualVibration(ei, w, zeta),
                  std::abs(ShaperTransfer(ei, p)) * std::exp(-zeta * w * ei.time_s[2]), 1e-14);
    }
  }
}

// 2. By the formula: ZV and ZVD leave nothing at the design mode.
TEST(Shaper, ZvAndZvdLeaveNoVibrationAtTheDesignMode) {
  for (double wn : {0.5, 5.537, 40.0}) {
    for (double zeta : {0.0, 0.02, 0.1, 0.3}) {
      EXPECT_LT(ResidualVibration(Design(ShaperKind::kZv, wn, zeta), wn, zeta), 1e-14);
      EXPECT_LT(ResidualVibration(Design(ShaperKind::kZvd, wn, zeta), wn, zeta), 1e-14);
      EXPECT_NEAR(ResidualVibration(Design(ShaperKind::kNone, wn, zeta), wn, zeta), 1.0, 1e-15);
    }
  }
}

// The linear damped pendulum x'' + 2ζω x' + ω² x = a(t) (a the trolley acceleration over l, l = 1
// here), driven by a shaped unit step of acceleration a(t) = Σ A_i H(t − t_i): classical RK4 with
// steps that land on every impulse time. The residual: the oscillation's amplitude about the
// static x = 1/ω² at t_end, √(e² + ((e' + ζω e)/ω_d)²), e = x − 1/ω².
double ContinuousResidual(const ImpulseSequence& s, double wn, double zeta, double t_end) {
  const double wd = wn * std::sqrt(1.0 - zeta * zeta);
  double x = 0.0, v = 0.0, t = 0.0, input = 0.0;
  auto rhs = [&](double xx, double vv) { return input - 2.0 * zeta * wn * vv - wn * wn * xx; };
  for (int i = 0; i <= s.count; ++i) {
    const double until = i < s.count ? s.time_s[i] : t_end;
    const int steps = std::max(1, static_cast<int>(std::ceil((until - t) / 2e-4)));
    const double h = (until - t) / steps;
    for (int k = 0; k < steps; ++k) {
      const double k1x = v, k1v = rhs(x, v);
      const double k2x = v + 0.5 * h * k1v, k2v = rhs(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
      const double k3x = v + 0.5 * h * k2v, k3v = rhs(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
      const double k4x = v + h * k3v, k4v = rhs(x + h * k3x, v + h * k3v);
      x += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
      v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    }
    t = until;
    if (i < s.count) input += s.amplitude[i];
  }
  const double e = x - 1.0 / (wn * wn);
  return std::hypot(e, (v + zeta * wn * e) / wd);
}

TEST(Shaper, SimulatedPendulumKeepsNoVibration) {
  for (double wn : {5.537, 12.0}) {
    for (double zeta : {0.0, 0.05}) {
      const double t_end = 4.0 * kPi / wn + 1.0;
      const double unshaped =
          ContinuousResidual(Design(ShaperKind::kNone, wn, zeta), wn, zeta, t_end);
      // The unshaped step leaves x − 1/ω² = −e^{−ζωt}(cos ω_d t + (ζω/ω_d) sin ω_d t)/ω²: the
      // amplitude e^{−ζω t}/(ω ω_d).
      const double wd = wn * std::sqrt(1.0 - zeta * zeta);
      EXPECT_NEAR(unshaped, std::exp(-zeta * wn * t_end) / (wn * wd), 1e-9 / (wn * wn));
      for (ShaperKind kind : {ShaperKind::kZv, ShaperKind::kZvd}) {
        const double shaped = ContinuousResidual(Design(kind, wn, zeta), wn, zeta, t_end);
        EXPECT_LT(shaped / unshaped, 1e-6)
            << "kind " << static_cast<int>(kind) << ", ω " << wn << ", ζ " << zeta;
      }
    }
  }
}

// The exact ZOH discretisation of x'' + 2ζω x' + ω² x = a: x_{k+1} = Φ x_k + Γ a_k.
struct DiscretePendulum {
  double phi[2][2];
  double gamma[2];
  DiscretePendulum(double wn, double zeta, double ts) {
    const double wd = wn * std::sqrt(1.0 - zeta * zeta), decay = std::exp(-zeta * wn * ts);
    const double c = std::cos(wd * ts), s = std::sin(wd * ts);
    phi[0][0] = decay * (c + zeta * wn / wd * s);
    phi[0][1] = decay * s / wd;
    phi[1][0] = -decay * wn * wn / wd * s;
    phi[1][1] = decay * (c - zeta * wn / wd * s);
    // Γ = (Φ − I) A⁻¹ B, A⁻¹ B = (−1/ω², 0).
    gamma[0] = -(phi[0][0] - 1.0) / (wn * wn);
    gamma[1] = -phi[1][0] / (wn * wn);
  }
};

// The sampled unit step of acceleration a_k = 1 (k ≥ 0) through the sampled shaper, on the ZOH
// pendulum; the residual amplitude after `samples` samples, as ContinuousResidual's.
double DiscreteResidual(const SampledShaper& d, double wn, double zeta, double ts, int samples) {
  const DiscretePendulum p(wn, zeta, ts);
  const double wd = wn * std::sqrt(1.0 - zeta * zeta);
  double x = 0.0, v = 0.0;
  for (int k = 0; k < samples; ++k) {
    double a = 0.0;
    for (int j = 0; j < d.count; ++j) a += d.delay[j] <= k ? d.weight[j] : 0.0;
    const double xn = p.phi[0][0] * x + p.phi[0][1] * v + p.gamma[0] * a;
    v = p.phi[1][0] * x + p.phi[1][1] * v + p.gamma[1] * a;
    x = xn;
  }
  const double e = x - 1.0 / (wn * wn);
  return std::hypot(e, (v + zeta * wn * e) / wd);
}

// 2. In discrete time, at T_s = 1 ms and 10 ms: the sampled ZV and ZVD leave below 1e-6 of the
// unshaped residual on the sampled pendulum. Rounding the impulse times to samples, or splitting
// them linearly without the correction, does not (which is why ShapeSampled solves for the
// weights).
TEST(Shaper, SampledRealisationKeepsTheZerosInDiscreteTime) {
  const double wn = std::sqrt(9.81 / 0.32);  // the paper's crane: 5.537 rad/s
  for (double ts : {1e-3, 1e-2}) {
    for (double zeta : {0.0, 0.05}) {
      const int samples = static_cast<int>(std::ceil((4.0 * kPi / wn + 1.0) / ts));
      SampledShaper none;
      none.count = 1;
      none.weight[0] = 1.0;
      const double unshaped = DiscreteResidual(none, wn, zeta, ts, samples);
      for (ShaperKind kind : {ShaperKind::kZv, ShaperKind::kZvd}) {
        SCOPED_TRACE(testing::Message()
                     << "kind " << static_cast<int>(kind) << ", T_s " << ts << ", ζ " << zeta);
        const ImpulseSequence s = Design(kind, wn, zeta);
        const SampledShaper d = Sampled(s, kind, wn, zeta, ts);
        // The DC gain and the exact zero, as the filter itself says.
        double dc = 0.0;
        for (int j = 0; j < d.count; ++j) dc += d.weight[j];
        EXPECT_NEAR(dc, 1.0, 1e-14);
        const std::complex<double> zp =
            std::exp(std::complex<double>(-zeta * wn, wn * std::sqrt(1.0 - zeta * zeta)) * ts);
        EXPECT_LT(std::abs(SampledTransfer(d, zp)), 1e-12);
        const double shaped = DiscreteResidual(d, wn, zeta, ts, samples);
        EXPECT_LT(shaped / unshaped, 1e-6)
            << "kind " << static_cast<int>(kind) << ", T_s " << ts << ", ζ " << zeta;

        // The naive realisations, for comparison: each impulse on its nearest sample, and the
        // linear split alone. Undamped only: damped (ω_d = 5.531 rad/s) the impulses fall within
        // 4 % of a sample at 1 kHz, where rounding happens to be nearly exact too.
        if (zeta != 0.0) continue;
        SampledShaper rounded, split;
        for (int i = 0; i < s.count; ++i) {
          const double position = s.time_s[i] / ts, n = std::floor(position);
          rounded.delay[rounded.count] = static_cast<int>(std::lround(position));
          rounded.weight[rounded.count++] = s.amplitude[i];
          split.delay[split.count] = static_cast<int>(n);
          split.weight[split.count++] = s.amplitude[i] * (1.0 - (position - n));
          split.delay[split.count] = static_cast<int>(n) + 1;
          split.weight[split.count++] = s.amplitude[i] * (position - n);
        }
        EXPECT_GT(DiscreteResidual(rounded, wn, zeta, ts, samples) / unshaped, 1e-5);
        EXPECT_GT(DiscreteResidual(split, wn, zeta, ts, samples) / unshaped, 1e-6);
      }
    }
  }
}

// EI by its claims: V at the design frequency, zero vibration either side, and below V over the
// band between. Undamped it is exact (the zeros at ω/ω_n = 1 ± arccos((1 − V)/(1 + V))/π); damped
// it is the published curve fit, held to what that fit achieves (shaper.cpp): V at ω_n within 5 %,
// the minima either side below 6 % of V, nowhere above 1.05 V between them.
TEST(Shaper, ExtraInsensitiveMeetsItsTolerance) {
  const double wn = 5.537;
  for (double v : {0.02, 0.05, 0.1, 0.5}) {
    const ImpulseSequence ei = Design(ShaperKind::kEi, wn, 0.0, v);
    EXPECT_NEAR(ResidualVibration(ei, wn, 0.0), v, 1e-14);
    const double offset = std::acos((1.0 - v) / (1.0 + v)) / kPi;
    EXPECT_LT(ResidualVibration(ei, wn * (1.0 - offset), 0.0), 1e-14);
    EXPECT_LT(ResidualVibration(ei, wn * (1.0 + offset), 0.0), 1e-14);
    for (double r = 1.0 - offset; r <= 1.0 + offset; r += 1e-3) {
      EXPECT_LE(ResidualVibration(ei, wn * r, 0.0), v * (1.0 + 1e-12)) << "ω/ω_n " << r;
    }
  }
  for (double zeta : {0.02, 0.05, 0.1, 0.2}) {
    for (double v : {0.02, 0.05, 0.1, 0.15}) {
      SCOPED_TRACE(testing::Message() << "ζ " << zeta << ", V " << v);
      const ImpulseSequence ei = Design(ShaperKind::kEi, wn, zeta, v);
      EXPECT_NEAR(ResidualVibration(ei, wn, zeta), v, 0.05 * v);
      // The lowest vibration on each side of ω_n (within ±40 %), and the highest between.
      double low_min = 1.0, high_min = 1.0, r_low = 0.0, r_high = 0.0;
      for (double r = 0.6; r <= 1.4; r += 1e-4) {
        const double vib = ResidualVibration(ei, wn * r, zeta);
        if (r < 1.0 && vib < low_min) low_min = vib, r_low = r;
        if (r > 1.0 && vib < high_min) high_min = vib, r_high = r;
      }
      EXPECT_LT(low_min, 0.06 * v);
      EXPECT_LT(high_min, 0.06 * v);
      EXPECT_LT(r_low, 0.95);
      EXPECT_GT(r_high, 1.05);
      double peak = 0.0;
      for (double r = r_low; r <= r_high; r += 1e-4) {
        peak = std::max(peak, ResidualVibration(ei, wn * r, zeta));
      }
      EXPECT_LE(peak, 1.05 * v);
    }
  }
}

// Insensitivity, the reason for ZVD and EI: the width of the band where V(ω) ≤ 5 % (around ω_n,
// undamped) grows from ZV (±3.2 %) to ZVD (±14 %) to EI (±20 %), and ZVD's vibration is flat at
// ω_n (a double zero: V = O(ε²)) where ZV's rises linearly (V ≈ (π/2) ε).
TEST(Shaper, ZvdAndEiAreLessSensitiveThanZv) {
  const double wn = 5.537;
  auto band = [&](const ImpulseSequence& s) {
    double r = 1.0;
    const double limit = 0.05 * (1.0 + 1e-12);  // EI is at 0.05 exactly at ω_n
    while (ResidualVibration(s, wn * r, 0.0) <= limit &&
           ResidualVibration(s, wn / r, 0.0) <= limit) {
      r += 1e-4;
    }
    return r - 1.0;
  };
  const ImpulseSequence zv = Design(ShaperKind::kZv, wn, 0.0);
  const ImpulseSequence zvd = Design(ShaperKind::kZvd, wn, 0.0);
  const ImpulseSequence ei = Design(ShaperKind::kEi, wn, 0.0, 0.05);
  const double bzv = band(zv), bzvd = band(zvd), bei = band(ei);
  EXPECT_NEAR(bzv, 0.032, 0.002);
  EXPECT_GT(bzvd, 3.0 * bzv);
  EXPECT_GT(bei, 1.3 * bzvd);
  for (double eps : {1e-2, 1e-3}) {
    EXPECT_NEAR(ResidualVibration(zv, wn * (1.0 + eps), 0.0) / eps, kPi / 2.0, 0.02);
    EXPECT_LT(ResidualVibration(zvd, wn * (1.0 + eps), 0.0) / eps, 3.0 * eps);
    EXPECT_LT(ResidualVibration(zvd, wn * (1.0 - eps), 0.0) / eps, 3.0 * eps);
  }
}

// 2b. The shaped step is the textbook staircase and the shaped ramp the convolution
// Σ A_i v (t − t_i)⁺. With impulse times on the sample grid (ω = 2π rad/s, half period 0.5 s,
// T_s = 10 ms) the sampled filter is the sequence itself; off the grid (the paper's crane, 1 ms)
// a ramp lags by Σ A_i t_i exactly once the shaper has passed.
TEST(Shaper, ShapedStepIsAStaircaseAndShapedRampLagsByTheMeanDelay) {
  const double wn = 2.0 * kPi, ts = 1e-2;
  for (ShaperKind kind : {ShaperKind::kZv, ShaperKind::kZvd, ShaperKind::kEi}) {
    const ImpulseSequence s = Design(kind, wn, 0.0);
    const SampledShaper d = Sampled(s, kind, wn, 0.0, ts);
    for (int k = 0; k < 200; ++k) {
      const double t = k * ts;
      double step = 0.0, ramp = 0.0, expected_step = 0.0, expected_ramp = 0.0;
      for (int j = 0; j < d.count; ++j) {
        if (d.delay[j] <= k) {
          step += d.weight[j];
          ramp += d.weight[j] * (k - d.delay[j]) * ts;
        }
      }
      for (int i = 0; i < s.count; ++i) {
        if (s.time_s[i] <= t + 1e-9) {
          expected_step += s.amplitude[i];
          expected_ramp += s.amplitude[i] * (t - s.time_s[i]);
        }
      }
      EXPECT_NEAR(step, expected_step, 1e-12) << "kind " << static_cast<int>(kind) << " t " << t;
      EXPECT_NEAR(ramp, expected_ramp, 1e-12) << "kind " << static_cast<int>(kind) << " t " << t;
    }
  }
  const double crane = std::sqrt(9.81 / 0.32);
  for (ShaperKind kind : {ShaperKind::kZv, ShaperKind::kZvd, ShaperKind::kEi}) {
    const ImpulseSequence s = Design(kind, crane, 0.0);
    const SampledShaper d = Sampled(s, kind, crane, 0.0, 1e-3);
    double lag = 0.0;
    for (int i = 0; i < s.count; ++i) lag += s.amplitude[i] * s.time_s[i];
    const int k = d.delay[d.count - 1] + 10;
    double ramp = 0.0;
    for (int j = 0; j < d.count; ++j) ramp += d.weight[j] * (k - d.delay[j]) * 1e-3;
    EXPECT_NEAR(ramp, k * 1e-3 - lag, 1e-12);
    // ZV's lag is half its length, π/(2ω_n) = 0.284 s; ZVD's and EI's (undamped) π/ω_n.
    EXPECT_NEAR(lag, kind == ShaperKind::kZv ? kPi / (2.0 * crane) : kPi / crane, 1e-12);
  }
}

// The pendulum's mode from the nominal crane: ω_n = √(g/l), ζ = d/(2 m_p l² ω_n); the rig-harsh
// damping 0.004 N m s/rad on the 1.4 kg payload and 0.2 m rope is the 0.005 its scenario states.
TEST(Shaper, PendulumModeFromTheNominalCrane) {
  const Mode paper = PendulumMode(9.81, 0.32, 0.73, 0.0);
  EXPECT_DOUBLE_EQ(paper.natural_frequency_radps, std::sqrt(9.81 / 0.32));
  EXPECT_EQ(paper.damping_ratio, 0.0);
  const Mode rig = PendulumMode(9.81, 0.2, 1.4, 0.004);
  EXPECT_NEAR(rig.damping_ratio, 0.004 / (2.0 * 1.4 * 0.04 * std::sqrt(9.81 / 0.2)), 1e-15);
  EXPECT_NEAR(rig.damping_ratio, 0.005, 0.0002);
}

}  // namespace
}  // namespace cranebench::shaped_pd
