// A measured ship-motion record (docs/design.md#ship-motion, ship model `table`): rows (t_i, φ_i, ψ_i[, z_i]) from a
// CSV file, interpolated per channel by a C² cubic spline with not-a-knot ends.
//
// On [t_i, t_{i+1}], h = t_{i+1} − t_i, a = (t_{i+1} − t)/h, b = 1 − a, with M_i = s''(t_i):
//   s(t)   = a y_i + b y_{i+1} + ((a³ − a) M_i + (b³ − b) M_{i+1}) h²/6
//   s'(t)  = (y_{i+1} − y_i)/h + ((1 − 3a²) M_i + (3b² − 1) M_{i+1}) h/6
//   s''(t) = a M_i + b M_{i+1}
// The M_i solve h_{i−1} M_{i−1} + 2(h_{i−1} + h_i) M_i + h_i M_{i+1} = 6(d_i − d_{i−1}),
// d_i = (y_{i+1} − y_i)/h_i, with not-a-knot ends (s''' continuous at t_1 and t_{n−2}).
//
// Why a cubic spline: the ship's acceleration enters M and n, so the interpolant must be C² or
// the plant's right-hand side jumps at every row and CVODE restarts its order there; a spline is
// the smoothest C² interpolant (it minimises ∫ s''²), exact for cubics, and its errors are O(h⁴),
// O(h³), O(h²) in value, rate and acceleration (‖f − s‖ ≤ 5/384 h⁴‖f⁗‖, ‖f' − s'‖ ≤ 1/24 h³‖f⁗‖,
// ‖f'' − s''‖ ≤ 3/8 h²‖f⁗‖ for a complete spline). A quintic Hermite with finite-difference slopes
// is also C² but takes its derivatives from local differences, which is no better on noisy data and
// worse on smooth data. Not-a-knot ends avoid the natural spline's false s'' = 0 at both ends. The
// spline interpolates: noise in a measured record reaches the accelerations amplified by ~6/h²;
// filter a noisy record before using it.
//
// Near the ends the not-a-knot condition's error decays in over ~1 s (measured up to 3.4× the
// interior bound on the rate at 100 Hz): start a record a second before the run if its first
// second matters.
//
// Outside [t_0, t_{n−1}] the end cubics are extended (the loader refuses a record that does not
// cover the run, so this only serves solver probes a hair past the end).
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "core/types.hpp"

namespace cranebench {

// A table that cannot be used: the 1-based line and column of the CSV text (0 = not tied to one)
// and the reason. The scenario loader adds the file name.
class ShipTableError : public std::invalid_argument {
 public:
  ShipTableError(std::size_t line, std::size_t column, const std::string& reason);
  std::size_t line() const { return line_; }
  std::size_t column() const { return column_; }
  const std::string& reason() const { return reason_; }

 private:
  std::size_t line_, column_;
  std::string reason_;
};

enum class AngleUnit { kDegrees, kRadians };

struct ShipTableOptions {
  AngleUnit units = AngleUnit::kDegrees;  // of roll and pitch; heave is always in m
  // Largest allowed step between rows. 0.1 s (≥ 10 Hz) keeps the spline's acceleration error
  // (≈ 3/8 h² ω² of the amplitude) below 1 % at 0.25 Hz and 4 % at 0.5 Hz, above which ship motion
  // carries little energy; a larger step is a dropout or a record too coarse for accelerations.
  double max_gap_s = 0.1;
};

// One interpolated channel.
class CubicSpline {
 public:
  CubicSpline() = default;
  // Needs ≥ 4 strictly increasing knots (checked by the caller).
  CubicSpline(const std::vector<double>& t, std::vector<double> y);

  struct Sample {
    double value, rate, acc;
  };
  // `interval` from FindInterval on the same knots.
  Sample Evaluate(const std::vector<double>& t, std::size_t interval, double time) const;

 private:
  std::vector<double> y_, second_;
};

class ShipTable {
 public:
  // Parses CSV text: comma-separated, 3 (t, roll, pitch) or 4 (+ heave) columns, the same in every
  // row; an optional header line (its first field is not a number); blank lines and lines starting
  // with '#' are skipped; t in s, strictly increasing, steps ≤ max_gap_s; ≥ 4 rows; every value a
  // finite number. Throws ShipTableError with the line and column.
  static ShipTable FromCsv(std::string_view text, const ShipTableOptions& options);

  // From columns already in SI units (rad, m). Line numbers in errors are row indices + 1.
  ShipTable(std::vector<double> t, std::vector<double> roll_rad, std::vector<double> pitch_rad,
            std::vector<double> heave_m, const ShipTableOptions& options);

  ShipState Sample(double t) const;

  double start_time() const { return t_.front(); }
  double end_time() const { return t_.back(); }
  std::size_t rows() const { return t_.size(); }
  bool has_heave() const { return has_heave_; }
  // CSV line of row i (for messages; row index + 1 when not built from text).
  std::size_t line_of_row(std::size_t i) const { return lines_.empty() ? i + 1 : lines_[i]; }
  double max_abs_roll() const { return max_abs_roll_; }
  double max_abs_pitch() const { return max_abs_pitch_; }

 private:
  ShipTable() = default;
  void Build(std::vector<double> roll, std::vector<double> pitch, std::vector<double> heave,
             const ShipTableOptions& options);

  std::vector<double> t_;
  std::vector<std::size_t> lines_;
  CubicSpline roll_, pitch_, heave_;
  bool has_heave_ = false;
  double max_abs_roll_ = 0.0, max_abs_pitch_ = 0.0;
};

}  // namespace cranebench
