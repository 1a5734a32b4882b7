// Ship model `spectrum` (plant/ship_spectrum.hpp): the spectra integrate to m0 = Hs²/16, the
// synthesised elevation has that variance over a long record, the shaped channels obey their
// second-order response, the first bin follows from the seed through the portable random mapping,
// and the seed alone decides the sea.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <vector>

#include "core/error.hpp"
#include "core/random.hpp"
#include "plant/ship_spectrum.hpp"

namespace cranebench {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

WaveSpectrumSettings Jonswap(std::uint64_t seed = 1) {
  WaveSpectrumSettings s;
  s.kind = WaveSpectrumKind::kJonswap;
  s.significant_height_m = 1.0;
  s.peak_period_s = 8.0;
  s.peak_enhancement = 3.3;
  s.seed = seed;
  return s;
}

WaveSpectrumSettings PiersonMoskowitz(std::uint64_t seed = 1) {
  WaveSpectrumSettings s = Jonswap(seed);
  s.kind = WaveSpectrumKind::kPiersonMoskowitz;
  s.peak_enhancement = 1.0;
  return s;
}

// Time-average of η² over [0, T] sampled every dt.
double RecordVariance(const std::vector<Harmonic>& elevation, double duration_s, double dt) {
  const ShipMotion motion(MotionChannel{}, MotionChannel{}, MotionChannel{0.0, elevation});
  double sum = 0.0, sum2 = 0.0;
  const long n = std::lround(duration_s / dt);
  for (long i = 0; i < n; ++i) {
    const double z = motion.Sample(static_cast<double>(i) * dt).heave;
    sum += z;
    sum2 += z * z;
  }
  const double mean = sum / static_cast<double>(n);
  return sum2 / static_cast<double>(n) - mean * mean;
}

TEST(WaveSpectrum, BothSpectraIntegrateToHsSquaredOver16) {
  for (const WaveSpectrumSettings& s : {Jonswap(), PiersonMoskowitz()}) {
    const WaveSpectrum spectrum(s);
    const double wp = kTwoPi / s.peak_period_s;
    // Below 0.2 ωp the density is < e⁻⁷⁰⁰; above 100 ωp the PM tail holds 1.25e-8 of m0.
    const double integral = spectrum.Integral(0.2 * wp, 100.0 * wp);
    EXPECT_NEAR(integral / spectrum.ZerothMoment(), 1.0, 1e-6);
    // The density peaks at ωp (exactly, for this form of S_PM and for γ^r, which peaks there too).
    EXPECT_GT(spectrum.Density(wp), spectrum.Density(0.99 * wp));
    EXPECT_GT(spectrum.Density(wp), spectrum.Density(1.01 * wp));
  }
  // DNV-RP-C205's normalising factor 1 − 0.287 ln γ approximates the exact one: measured 0.2 %
  // off at γ = 3.3 and 1.8 % at γ = 7 (it is a fit); tolerance 2 %.
  for (double gamma : {1.5, 2.0, 3.3, 5.0, 7.0}) {
    WaveSpectrumSettings s = Jonswap();
    s.peak_enhancement = gamma;
    const double exact = WaveSpectrum(s).normalisation();
    const double ratio = exact / (1.0 - 0.287 * std::log(gamma));
    std::printf("gamma %.1f: C = %.5f, DNV %.5f (ratio %.4f)\n", gamma, exact,
                1.0 - 0.287 * std::log(gamma), ratio);
    EXPECT_NEAR(ratio, 1.0, 0.02) << "gamma " << gamma;
  }
}

TEST(WaveSpectrum, SynthesisedElevationHasVarianceM0) {
  // Three checks per spectrum and seed, each with its own source of error:
  //  (a) E[η²] = Σ a_k²/2 against ∫_band S dω: stratified sampling (one random ω per bin). The
  //      JONSWAP peak (width σωp = 0.055 rad/s) spans only ~3 bins of Δω = 0.018 rad/s, so where
  //      the draws fall inside those bins moves the sum; measured ≤ 1.9 % over 20 seas,
  //      tolerance 3 %.
  //  (b) ∫_band S against m0: the default band [0.5 f_p, 5 f_p] leaves out 1 − e^{−5/4·5⁻⁴} ≈ 0.2 %
  //      of the PM tail (less for JONSWAP); tolerance 0.5 %.
  //  (c) the time-averaged η² of a 3-hour record (the usual sea-keeping record length) against m0:
  //      with deterministic amplitudes the only extra error is the cross terms a_j a_k
  //      sinc((ω_j − ω_k) T) of close frequency pairs on top of (a); measured ≤ 1.9 % over 20
  //      seas, tolerance 4 %. Sampled at 2 Hz, above the Nyquist rate of the 0.625 Hz band edge.
  double worst_sum = 0.0, worst_record = 0.0;
  for (const WaveSpectrumSettings& base : {Jonswap(), PiersonMoskowitz()}) {
    for (std::uint64_t seed = 1; seed <= 10; ++seed) {
      WaveSpectrumSettings s = base;
      s.seed = seed;
      const WaveSpectrum spectrum(s);
      const std::vector<Harmonic> eta = SynthesizeWaveElevation(s);
      ASSERT_EQ(eta.size(), 200u);
      double expected = 0.0;
      for (const Harmonic& h : eta) expected += 0.5 * h.amplitude * h.amplitude;
      const double band = spectrum.Integral(kTwoPi * s.band_min_hz(), kTwoPi * s.band_max_hz());
      const double m0 = spectrum.ZerothMoment();
      EXPECT_NEAR(expected / band, 1.0, 0.03) << "seed " << seed;
      worst_sum = std::max(worst_sum, std::abs(expected / band - 1.0));
      EXPECT_NEAR(band / m0, 1.0, 0.005);
      const double record = RecordVariance(eta, 3.0 * 3600.0, 0.5);
      EXPECT_NEAR(record / m0, 1.0, 0.04) << "seed " << seed;
      worst_record = std::max(worst_record, std::abs(record / m0 - 1.0));
    }
  }
  std::printf(
      "sum a^2/2 vs band integral: worst %.4f; 3 h record variance vs Hs^2/16: worst %.4f "
      "(20 seas)\n",
      worst_sum, worst_record);
}

TEST(WaveSpectrum, SameSeedSameSeaDifferentSeedDifferentSea) {
  const std::vector<Harmonic> a = SynthesizeWaveElevation(Jonswap(7));
  const std::vector<Harmonic> b = SynthesizeWaveElevation(Jonswap(7));
  const std::vector<Harmonic> c = SynthesizeWaveElevation(Jonswap(8));
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].amplitude, b[k].amplitude);
    EXPECT_EQ(a[k].frequency_hz, b[k].frequency_hz);
    EXPECT_EQ(a[k].phase_rad, b[k].phase_rad);
  }
  const ShipMotion sa(MotionChannel{}, MotionChannel{}, MotionChannel{0.0, a});
  const ShipMotion sb(MotionChannel{}, MotionChannel{}, MotionChannel{0.0, b});
  const ShipMotion sc(MotionChannel{}, MotionChannel{}, MotionChannel{0.0, c});
  double max_difference = 0.0;
  for (double t = 0.0; t < 100.0; t += 0.5) {
    EXPECT_EQ(sa.Sample(t).heave, sb.Sample(t).heave);
    max_difference = std::max(max_difference, std::abs(sa.Sample(t).heave - sc.Sample(t).heave));
  }
  // σ_η = Hs/4 = 0.25 m: two independent seas differ by that much somewhere within 100 s.
  EXPECT_GT(max_difference, 0.1);
}

// The portable mapping of the standard engine's output (tests/core/test_random.cpp) fixes the first
// bin of seed 1 on every platform: u_0, v_0 are outputs 1 and 2.
TEST(WaveSpectrum, FirstBinIsFixedByTheSeedOnEveryPlatform) {
  std::mt19937_64 seeded(1);
  const double u0 = UniformFromRaw(seeded());
  const double v0 = UniformFromRaw(seeded());
  const WaveSpectrumSettings s = Jonswap(1);
  const std::vector<Harmonic> eta = SynthesizeWaveElevation(s);
  const double d_omega = kTwoPi * (s.band_max_hz() - s.band_min_hz()) / s.components;
  EXPECT_DOUBLE_EQ(eta[0].frequency_hz * kTwoPi, kTwoPi * s.band_min_hz() + u0 * d_omega);
  EXPECT_DOUBLE_EQ(eta[0].phase_rad, kTwoPi * v0);
}

TEST(WaveSpectrum, FrequenciesOnePerBinAndAmplitudesFromTheDensity) {
  WaveSpectrumSettings s = PiersonMoskowitz(3);
  s.components = 50;
  s.min_frequency_hz = 0.05;
  s.max_frequency_hz = 0.55;
  const WaveSpectrum spectrum(s);
  const std::vector<Harmonic> eta = SynthesizeWaveElevation(s);
  const double bin_hz = 0.01;
  for (std::size_t k = 0; k < eta.size(); ++k) {
    EXPECT_GE(eta[k].frequency_hz, 0.05 + static_cast<double>(k) * bin_hz - 1e-15);
    EXPECT_LT(eta[k].frequency_hz, 0.05 + static_cast<double>(k + 1) * bin_hz + 1e-15);
    const double w = kTwoPi * eta[k].frequency_hz;
    EXPECT_NEAR(eta[k].amplitude, std::sqrt(2.0 * spectrum.Density(w) * kTwoPi * bin_hz), 1e-15);
    EXPECT_GE(eta[k].phase_rad, 0.0);
    EXPECT_LT(eta[k].phase_rad, kTwoPi);
  }
}

TEST(WaveSpectrum, ShapedChannelsObeyTheirSecondOrderResponse) {
  // c̈ + 2ζωn ċ + ωn² c = G ωn² η must hold at every instant, with ċ, c̈ the analytic rates of the
  // compiled harmonics. Each term is ~ωn² |c| ≲ 1; rounding over 200 components gives ~1e-15, the
  // bound 1e-12 is loose but 1e6 below any modelling error (a sign or a missing ζ shows as O(1)).
  const WaveSpectrumSettings s = Jonswap(5);
  const std::vector<Harmonic> eta = SynthesizeWaveElevation(s);
  const SecondOrderResponse roll{9.0, 0.08, 3.0 * std::numbers::pi / 180.0};
  const SecondOrderResponse pitch{6.0, 0.3, 1.5 * std::numbers::pi / 180.0};
  const SecondOrderResponse heave{7.0, 0.4, 0.5};
  const ShipMotion ship = ShipMotionFromSpectrum(s, roll, pitch, heave);
  const ShipMotion waves(MotionChannel{}, MotionChannel{}, MotionChannel{0.0, eta});
  ASSERT_FALSE(ship.still());
  for (double t = 0.0; t < 600.0; t += 7.3) {
    const ShipState x = ship.Sample(t);
    const double z = waves.Sample(t).heave;
    auto residual = [z](const SecondOrderResponse& r, double c, double cd, double cdd) {
      const double wn = kTwoPi / r.natural_period_s;
      return cdd + 2.0 * r.damping_ratio * wn * cd + wn * wn * c - r.gain * wn * wn * z;
    };
    EXPECT_NEAR(residual(roll, x.roll, x.roll_rate, x.roll_acc), 0.0, 1e-12) << t;
    EXPECT_NEAR(residual(pitch, x.pitch, x.pitch_rate, x.pitch_acc), 0.0, 1e-12) << t;
    EXPECT_NEAR(residual(heave, x.heave, x.heave_rate, x.heave_acc), 0.0, 1e-12) << t;
  }
  // Static gain and resonance: |H(0)| = G, |H(ωn)| = G/(2ζ) with a 90° lag.
  const double wn = kTwoPi / roll.natural_period_s;
  EXPECT_NEAR(std::abs(roll.At(0.0)), roll.gain, 1e-15);
  EXPECT_NEAR(std::abs(roll.At(wn)), roll.gain / (2.0 * roll.damping_ratio), 1e-15);
  EXPECT_NEAR(std::arg(roll.At(wn)), -std::numbers::pi / 2.0, 1e-15);
}

TEST(WaveSpectrum, SharedFrequencyPathAgreesWithPerChannelSums) {
  // The three channels of a spectrum share their frequencies: ShipMotion sums them with one
  // sin/cos per frequency. Against the per-channel sums (each channel alone) the values agree to
  // rounding (~1e-16 of Σ|A|), and the rates and accelerations are the derivatives of the values
  // (central differences, h = 1e-4 s: error h²/6 |c⁗| ≲ 1e-9).
  const WaveSpectrumSettings s = Jonswap(11);
  const std::vector<Harmonic> eta = SynthesizeWaveElevation(s);
  const MotionChannel roll = ShapeResponse(eta, {9.0, 0.08, 0.05});
  const MotionChannel heave = ShapeResponse(eta, {7.0, 0.4, 0.5});
  const ShipMotion shared(roll, MotionChannel{}, heave);
  const ShipMotion roll_only(roll, MotionChannel{}, MotionChannel{});
  const ShipMotion heave_only(MotionChannel{}, MotionChannel{}, heave);
  const double h = 1e-4;
  for (double t = 0.3; t < 200.0; t += 3.1) {
    const ShipState a = shared.Sample(t);
    EXPECT_NEAR(a.roll, roll_only.Sample(t).roll, 1e-15);
    EXPECT_NEAR(a.roll_rate, roll_only.Sample(t).roll_rate, 1e-15);
    EXPECT_NEAR(a.roll_acc, roll_only.Sample(t).roll_acc, 1e-15);
    EXPECT_NEAR(a.heave, heave_only.Sample(t).heave, 1e-14);
    EXPECT_NEAR(a.heave_acc, heave_only.Sample(t).heave_acc, 1e-14);
    EXPECT_EQ(a.pitch, 0.0);
    const ShipState p = shared.Sample(t + h), m = shared.Sample(t - h);
    EXPECT_NEAR((p.heave - m.heave) / (2 * h), a.heave_rate, 1e-8);
    EXPECT_NEAR((p.heave_rate - m.heave_rate) / (2 * h), a.heave_acc, 1e-8);
    EXPECT_NEAR((p.roll_rate - m.roll_rate) / (2 * h), a.roll_acc, 1e-8);
  }
}

TEST(WaveSpectrum, InvalidSettingsNameTheField) {
  auto error = [](WaveSpectrumSettings s) -> std::string {
    try {
      s.Validate();
    } catch (const ParameterError& e) {
      return e.what();
    }
    return "";
  };
  WaveSpectrumSettings s = Jonswap();
  s.significant_height_m = 0.0;
  EXPECT_EQ(error(s), "hs_m: must be > 0, got 0");
  s = Jonswap();
  s.peak_period_s = -8.0;
  EXPECT_EQ(error(s), "tp_s: must be > 0, got -8");
  s = Jonswap();
  s.peak_enhancement = 0.5;
  EXPECT_EQ(error(s), "gamma: must be in [1, 20] (JONSWAP mean 3.3), got 0.5");
  s = Jonswap();
  s.components = 0;
  EXPECT_EQ(error(s), "components: must be in [1, 10000], got 0");
  s = Jonswap();
  s.min_frequency_hz = 0.3;
  s.max_frequency_hz = 0.2;
  EXPECT_EQ(error(s), "max_frequency_hz: must be above min_frequency_hz (0.3 Hz), got 0.2");
  s = Jonswap();
  s.min_frequency_hz = 0.7;  // above the default 5 f_p = 0.625 Hz
  EXPECT_EQ(error(s), "max_frequency_hz: must be above min_frequency_hz (0.7 Hz), got 0.625");
  SecondOrderResponse r{10.0, 0.0, 1.0};
  try {
    r.Validate();
    ADD_FAILURE() << "zero damping accepted";
  } catch (const ParameterError& e) {
    EXPECT_STREQ(e.what(), "damping_ratio: must be > 0, got 0");
  }
}

}  // namespace
}  // namespace cranebench
