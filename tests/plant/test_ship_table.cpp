// Ship model `table` (plant/ship_table.hpp): a record sampled from known harmonics gives back their
// analytic rates and accelerations within the spline's error bounds; the spline reproduces cubics
// exactly on uneven steps; the CSV reader's every refusal names the line, the column and the
// reason.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include "plant/ship_motion.hpp"
#include "plant/ship_table.hpp"

namespace cranebench {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// The shipped Sea State 3 record (docs/design.md#ship-motion) plus a heave harmonic, written as CSV in degrees and
// metres at `rate_hz` over [0, duration] with 17 significant digits (rounding adds ~1e-17).
std::string HarmonicCsv(const ShipMotion& ship, double rate_hz, double duration_s,
                        bool header = true) {
  std::string out = header ? "t_s,roll_deg,pitch_deg,heave_m\n" : "";
  const long n = std::lround(duration_s * rate_hz);
  char line[160];
  for (long i = 0; i <= n; ++i) {
    const double t = static_cast<double>(i) / rate_hz;
    const ShipState s = ship.Sample(t);
    std::snprintf(line, sizeof line, "%.17g,%.17g,%.17g,%.17g\n", t, s.roll / kDeg, s.pitch / kDeg,
                  s.heave);
    out += line;
  }
  return out;
}

ShipMotion HarmonicShip() {
  ShipMotion ss3 = ShipMotion::SeaState3();
  return ShipMotion(ss3.roll(), ss3.pitch(), MotionChannel{0.0, {{0.05, 0.15, 0.4}}});
}

// Σ_k A_k ω_k⁴: a bound on |c⁗| of a channel.
double FourthDerivativeBound(const MotionChannel& c) {
  double b = 0.0;
  for (const Harmonic& h : c.harmonics) {
    b += std::abs(h.amplitude) * std::pow(2.0 * std::numbers::pi * h.frequency_hz, 4);
  }
  return b;
}

TEST(ShipTable, HarmonicRecordAt100HzGivesBackAnalyticRatesAndAccelerations) {
  // A complete cubic spline obeys |f − s| ≤ 5/384 h⁴ M4, |f' − s'| ≤ 1/24 h³ M4,
  // |f'' − s''| ≤ 3/8 h² M4, M4 = max|f⁗| (Hall & Meyer 1976). The not-a-knot spline has the same
  // orders; away from the ends (measured ≤ 0.22 of each bound) the tolerance is the bound itself.
  // Within 1 s of either end the end condition's error decays in from the boundary (measured up
  // to 3.4× the rate bound); tolerance 5× there. At 100 Hz the acceleration bound is
  // 3/8 · 1e-4 · M4, i.e. 4e-5 of the roll acceleration amplitude.
  const ShipMotion truth = HarmonicShip();
  const double rate_hz = 100.0, h = 1.0 / rate_hz;
  const ShipTable table = ShipTable::FromCsv(HarmonicCsv(truth, rate_hz, 120.0), {});
  ASSERT_EQ(table.rows(), 12001u);
  ASSERT_TRUE(table.has_heave());
  const ShipMotion ship(std::make_shared<const ShipTable>(table));
  const MotionChannel* channels[] = {&truth.roll(), &truth.pitch(), &truth.heave()};
  // error / bound for value, rate, acceleration; interior ([1 s, 119 s]) and end regions
  double worst_ratio[2][3] = {{0.0, 0.0, 0.0}, {0.0, 0.0, 0.0}};
  for (double t = 0.0; t <= 120.0; t += 0.0137) {  // off the knots, ends included
    const ShipState a = ship.Sample(t), b = truth.Sample(t);
    const double values[3][2][3] = {
        {{a.roll, a.roll_rate, a.roll_acc}, {b.roll, b.roll_rate, b.roll_acc}},
        {{a.pitch, a.pitch_rate, a.pitch_acc}, {b.pitch, b.pitch_rate, b.pitch_acc}},
        {{a.heave, a.heave_rate, a.heave_acc}, {b.heave, b.heave_rate, b.heave_acc}}};
    for (int c = 0; c < 3; ++c) {
      const double m4 = FourthDerivativeBound(*channels[c]);
      const double bounds[3] = {5.0 / 384.0 * std::pow(h, 4) * m4, 1.0 / 24.0 * std::pow(h, 3) * m4,
                                3.0 / 8.0 * h * h * m4};
      for (int d = 0; d < 3; ++d) {
        // + 1e-13: the rounding of the CSV values (~1e-17) amplified by up to 6/h² in s''.
        const double error = std::abs(values[c][0][d] - values[c][1][d]);
        const int region = t >= 1.0 && t <= 119.0 ? 0 : 1;
        EXPECT_LE(error, (region == 0 ? 1.0 : 5.0) * bounds[d] + 1e-13)
            << "channel " << c << " derivative " << d << " t = " << t;
        worst_ratio[region][d] = std::max(worst_ratio[region][d], error / bounds[d]);
      }
    }
  }
  for (int region = 0; region < 2; ++region) {
    std::printf(
        "100 Hz table vs analytic, %s: worst error / bound: value %.3f, rate %.3f, acc %.3f\n",
        region == 0 ? "interior" : "first/last second", worst_ratio[region][0],
        worst_ratio[region][1], worst_ratio[region][2]);
  }
  // In absolute terms, for roll: M4 = 2° (π/4)⁴ + 0.5° (π/2)⁴ = 0.067 rad/s⁴.
  const double m4_roll = FourthDerivativeBound(truth.roll());
  EXPECT_NEAR(m4_roll, 0.0670, 1e-3);
}

TEST(ShipTable, SplineReproducesACubicExactlyOnUnevenSteps) {
  // A not-a-knot spline through samples of a cubic is that cubic (the end conditions hold for it):
  // values, rates and accelerations to rounding.
  auto f = [](double t) { return 0.3 - 0.2 * t + 0.05 * t * t - 0.004 * t * t * t; };
  auto fd = [](double t) { return -0.2 + 0.1 * t - 0.012 * t * t; };
  auto fdd = [](double t) { return 0.1 - 0.024 * t; };
  std::vector<double> t, roll, pitch;
  double time = 0.0;
  for (int i = 0; i < 40; ++i) {
    t.push_back(time);
    roll.push_back(f(time));
    pitch.push_back(-f(time));
    time += 0.05 + 0.04 * std::sin(1.7 * i);  // steps between 0.01 and 0.09 s
  }
  ShipTableOptions options;
  options.units = AngleUnit::kRadians;
  const ShipTable table(t, roll, pitch, {}, options);
  EXPECT_FALSE(table.has_heave());
  for (double x = 0.0; x <= t.back(); x += 0.0071) {
    const ShipState s = table.Sample(x);
    EXPECT_NEAR(s.roll, f(x), 1e-13) << x;
    EXPECT_NEAR(s.roll_rate, fd(x), 1e-11) << x;
    EXPECT_NEAR(s.roll_acc, fdd(x), 1e-9) << x;
    EXPECT_NEAR(s.pitch_acc, -fdd(x), 1e-9) << x;
    EXPECT_EQ(s.heave, 0.0);
  }
}

TEST(ShipTable, CsvFormsHeaderlessCommentsRadiansAndThreeColumns) {
  const std::string text =
      "# IMU record\n"
      "0, 1.0, -1.0\n"
      "0.05,1.0,-1.0\n"
      "\n"
      "0.1,1.0,-1.0\r\n"
      "0.15,1.0,-1.0\n"
      "0.2,1.0,-1.0";  // no final newline
  ShipTableOptions options;
  options.units = AngleUnit::kDegrees;
  const ShipTable degrees = ShipTable::FromCsv(text, options);
  EXPECT_EQ(degrees.rows(), 5u);
  EXPECT_FALSE(degrees.has_heave());
  EXPECT_EQ(degrees.line_of_row(0), 2u);
  EXPECT_EQ(degrees.line_of_row(2), 5u);
  EXPECT_NEAR(degrees.Sample(0.07).roll, kDeg, 1e-15);
  EXPECT_NEAR(degrees.Sample(0.07).pitch, -kDeg, 1e-15);
  EXPECT_NEAR(degrees.Sample(0.07).roll_rate, 0.0, 1e-13);
  options.units = AngleUnit::kRadians;
  EXPECT_NEAR(ShipTable::FromCsv(text, options).Sample(0.12).roll, 1.0, 1e-14);
}

std::string CsvError(const std::string& text, double max_gap_s = 0.1) {
  ShipTableOptions options;
  options.max_gap_s = max_gap_s;
  try {
    (void)ShipTable::FromCsv(text, options);
  } catch (const ShipTableError& e) {
    return e.what();
  }
  return "";
}

TEST(ShipTable, EveryRefusalNamesLineColumnAndReason) {
  const std::string good = "t,roll,pitch\n0,0,0\n0.05,0,0\n0.1,0,0\n0.15,0,0\n";
  EXPECT_EQ(CsvError(good), "");
  EXPECT_EQ(CsvError("t,roll,pitch\n0,0,0\n0.05,0,0\n0.05,0,0\n0.1,0,0\n0.15,0,0\n"),
            "line 4, column 1 (t): duplicate time 0.05 s (also on line 3)");
  EXPECT_EQ(CsvError("0,0,0\n0.05,0,0\n0.04,0,0\n0.1,0,0\n"),
            "line 3, column 1 (t): time 0.04 s is before 0.05 s on line 2: times must increase");
  EXPECT_EQ(CsvError("0,0,0\n0.05,0,0\n0.5,0,0\n0.55,0,0\n"),
            "line 3, column 1 (t): gap of 0.45 s after t = 0.05 s (line 2) exceeds max_gap_s = "
            "0.1 s");
  EXPECT_EQ(CsvError("0,0,0\n0.05,0,0\n0.5,0,0\n0.55,0,0\n", 0.5), "");
  // A 10 Hz record as typed: 0.4 − 0.3 = 0.10000000000000003 is not a gap beyond 0.1 s.
  EXPECT_EQ(CsvError("0,0,0\n0.1,0,0\n0.2,0,0\n0.3,0,0\n0.4,0,0\n"), "");
  EXPECT_EQ(CsvError("0,0,0\n0.05,nan,0\n0.1,0,0\n0.15,0,0\n"),
            "line 2, column 2 (roll): not a finite number: 'nan'");
  EXPECT_EQ(CsvError("0,0,0\n0.05,0,inf\n0.1,0,0\n0.15,0,0\n"),
            "line 2, column 3 (pitch): not a finite number: 'inf'");
  EXPECT_EQ(CsvError("0,0,0,0\n0.05,0,0,1e999\n0.1,0,0,0\n0.15,0,0,0\n"),
            "line 2, column 4 (heave): number out of the double range: '1e999'");
  EXPECT_EQ(CsvError("0,0,0\n0.05,0,zero\n0.1,0,0\n0.15,0,0\n"),
            "line 2, column 3 (pitch): not a number: 'zero'");
  EXPECT_EQ(CsvError("0,0,0\n0.05,,0\n0.1,0,0\n0.15,0,0\n"),
            "line 2, column 2 (roll): not a number: ''");
  EXPECT_EQ(CsvError("0,0,0\n0.05,0,0,0\n"), "line 2: has 4 columns, expected 3 as in line 1");
  EXPECT_EQ(CsvError("t,roll,pitch,heave\n0,0,0\n"),
            "line 2: has 3 columns, expected 4 as in the header");
  EXPECT_EQ(CsvError("0,0\n"),
            "line 1: has 2 columns, expected 3 (t, roll, pitch) or 4 (t, roll, pitch, heave)");
  EXPECT_EQ(CsvError("time,roll\n"),
            "line 1: header has 2 columns, expected 3 (t, roll, pitch) or 4 (t, roll, pitch, "
            "heave)");
  EXPECT_EQ(CsvError("t,roll,pitch\n0,0,0\n0.05,0,0\n0.1,0,0\n"),
            "too few rows: 3, a cubic spline with not-a-knot ends needs at least 4");
  EXPECT_EQ(CsvError("t,roll,pitch\n# nothing\n"), "no data rows");
  EXPECT_EQ(CsvError(""), "no data rows");
  // A second header is data that does not parse.
  EXPECT_EQ(CsvError("t,roll,pitch\n0,0,0\nt,roll,pitch\n"),
            "line 3, column 1 (t): not a number: 't'");
}

}  // namespace
}  // namespace cranebench
