#include "plant/ship_spectrum.hpp"

#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include "core/error.hpp"
#include "core/format.hpp"
#include "core/random.hpp"

namespace cranebench {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

void RequireFinite(const char* field, double value) {
  if (!std::isfinite(value))
    throw ParameterError(field, "must be finite, got " + FormatNumber(value));
}

// Pierson–Moskowitz shape with Hs = 1 and ωp = 1 at x = ω/ωp: (5/16) x⁻⁵ exp(−(5/4) x⁻⁴).
double UnitPiersonMoskowitz(double x) {
  if (!(x > 0.0)) return 0.0;
  const double inv4 = 1.0 / (x * x * x * x);
  const double exponent = 1.25 * inv4;
  if (exponent > 700.0) return 0.0;  // below ~0.2 ωp the density underflows; avoids inf·0
  return 5.0 / 16.0 * inv4 / x * std::exp(-exponent);
}

// γ^r − 1 of JONSWAP at x = ω/ωp.
double PeakEnhancementExcess(double gamma, double x) {
  const double sigma = x <= 1.0 ? 0.07 : 0.09;
  const double r = std::exp(-(x - 1.0) * (x - 1.0) / (2.0 * sigma * sigma));
  return std::expm1(r * std::log(gamma));
}

template <typename F>
double Simpson(F f, double a, double b, int panels) {
  const double h = (b - a) / panels;
  double sum = f(a) + f(b);
  for (int i = 1; i < panels; ++i) sum += (i % 2 == 1 ? 4.0 : 2.0) * f(a + i * h);
  return sum * h / 3.0;
}

}  // namespace

double WaveSpectrumSettings::band_min_hz() const {
  return std::isnan(min_frequency_hz) ? 0.5 / peak_period_s : min_frequency_hz;
}

double WaveSpectrumSettings::band_max_hz() const {
  return std::isnan(max_frequency_hz) ? 5.0 / peak_period_s : max_frequency_hz;
}

void WaveSpectrumSettings::Validate() const {
  CheckFieldRanges(*this);
  if (!(band_max_hz() > band_min_hz())) {
    throw ParameterError("max_frequency_hz", "must be above min_frequency_hz (" +
                                                 FormatNumber(band_min_hz()) + " Hz), got " +
                                                 FormatNumber(band_max_hz()));
  }
}

WaveSpectrum::WaveSpectrum(const WaveSpectrumSettings& settings)
    : settings_(settings), peak_omega_(kTwoPi / settings.peak_period_s) {
  settings_.Validate();
  if (settings_.kind == WaveSpectrumKind::kJonswap && settings_.peak_enhancement != 1.0) {
    // ∫ S_PM γ^r = ∫ S_PM + ∫ S_PM (γ^r − 1); the excess lives within ±10σ of the peak
    // (γ^r − 1 < ln γ · e⁻⁵⁰ outside), integrated in units of ωp on 4000 Simpson panels.
    const double gamma = settings_.peak_enhancement;
    const double excess = Simpson(
        [gamma](double x) { return UnitPiersonMoskowitz(x) * PeakEnhancementExcess(gamma, x); },
        1.0 - 10.0 * 0.07, 1.0 + 10.0 * 0.09, 4000);
    // ∫₀^∞ of the unit PM shape in x is 1/16, by the substitution u = (5/4) x⁻⁴.
    normalisation_ = (1.0 / 16.0) / (1.0 / 16.0 + excess);
  }
}

double WaveSpectrum::Density(double omega) const {
  const double x = omega / peak_omega_;
  double s = UnitPiersonMoskowitz(x);
  if (settings_.kind == WaveSpectrumKind::kJonswap && settings_.peak_enhancement != 1.0) {
    s *= normalisation_ * (1.0 + PeakEnhancementExcess(settings_.peak_enhancement, x));
  }
  // S(ω) = Hs² / ωp · S_unit(ω/ωp)
  return settings_.significant_height_m * settings_.significant_height_m / peak_omega_ * s;
}

double WaveSpectrum::ZerothMoment() const {
  return settings_.significant_height_m * settings_.significant_height_m / 16.0;
}

double WaveSpectrum::Integral(double omega0, double omega1) const {
  return Simpson([this](double w) { return Density(w); }, omega0, omega1, 20000);
}

std::vector<Harmonic> SynthesizeWaveElevation(const WaveSpectrumSettings& settings) {
  const WaveSpectrum spectrum(settings);
  const double omega_min = kTwoPi * settings.band_min_hz();
  const double omega_max = kTwoPi * settings.band_max_hz();
  const int n = settings.components;
  const double d_omega = (omega_max - omega_min) / n;
  std::mt19937_64 rng(settings.seed);
  std::vector<Harmonic> out;
  out.reserve(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    const double u = UniformFromRaw(rng());
    const double v = UniformFromRaw(rng());
    const double omega = omega_min + (k + u) * d_omega;
    Harmonic h;
    h.amplitude = std::sqrt(2.0 * spectrum.Density(omega) * d_omega);
    h.frequency_hz = omega / kTwoPi;
    h.phase_rad = kTwoPi * v;
    out.push_back(h);
  }
  return out;
}

std::complex<double> SecondOrderResponse::At(double omega) const {
  const double wn = kTwoPi / natural_period_s;
  return gain * wn * wn /
         std::complex<double>(wn * wn - omega * omega, 2.0 * damping_ratio * wn * omega);
}

void SecondOrderResponse::Validate() const {
  CheckFieldRanges(*this);
  RequireFinite("gain", gain);
}

MotionChannel ShapeResponse(const std::vector<Harmonic>& elevation,
                            const SecondOrderResponse& response) {
  response.Validate();
  MotionChannel c;
  c.harmonics.reserve(elevation.size());
  for (const Harmonic& e : elevation) {
    const std::complex<double> h = response.At(kTwoPi * e.frequency_hz);
    c.harmonics.push_back(
        Harmonic{std::abs(h) * e.amplitude, e.frequency_hz, e.phase_rad + std::arg(h)});
  }
  return c;
}

ShipMotion ShipMotionFromSpectrum(const WaveSpectrumSettings& settings,
                                  const std::optional<SecondOrderResponse>& roll,
                                  const std::optional<SecondOrderResponse>& pitch,
                                  const std::optional<SecondOrderResponse>& heave) {
  const std::vector<Harmonic> elevation = SynthesizeWaveElevation(settings);
  auto shape = [&](const std::optional<SecondOrderResponse>& r) {
    return r ? ShapeResponse(elevation, *r) : MotionChannel{};
  };
  return ShipMotion(shape(roll), shape(pitch), shape(heave));
}

}  // namespace cranebench
