// Text formatting shared by every output (core/format.hpp): numbers as the shortest text that
// parses back to the same double, integers as std::to_string writes them, and RFC 4180 CSV fields.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <random>
#include <string>

#include "core/format.hpp"

namespace cranebench {
namespace {

TEST(Format, FmtIsShortestRoundTrip) {
  EXPECT_EQ(FormatNumber(0.1), "0.1");
  EXPECT_EQ(FormatNumber(-1.0), "-1");
  EXPECT_EQ(FormatNumber(0.73), "0.73");
  EXPECT_EQ(FormatNumber(1e300), "1e+300");
  EXPECT_EQ(FormatNumber(1.0 / 3.0), "0.3333333333333333");
  EXPECT_EQ(FormatNumber(42), "42");
  EXPECT_EQ(FormatNumber(std::int64_t{-7}), "-7");
}

TEST(Format, SpecialValuesAndSmallNumbersAsTheHeaderSays) {
  EXPECT_EQ(FormatNumber(1.4), "1.4");
  EXPECT_EQ(FormatNumber(1e-9), "1e-09");
  EXPECT_EQ(FormatNumber(0.0), "0");
  EXPECT_EQ(FormatNumber(-0.0), "-0");
  EXPECT_EQ(FormatNumber(std::numeric_limits<double>::quiet_NaN()), "nan");
  EXPECT_EQ(FormatNumber(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(FormatNumber(-std::numeric_limits<double>::infinity()), "-inf");
  EXPECT_EQ(FormatNumber(std::numeric_limits<double>::denorm_min()), "5e-324");
  EXPECT_EQ(FormatNumber(std::numeric_limits<double>::max()), "1.7976931348623157e+308");
  EXPECT_EQ(FormatNumber(std::uint64_t{18446744073709551615ull}), "18446744073709551615");
}

TEST(Format, EveryFiniteDoubleParsesBackToItself) {
  // Random bit patterns cover every exponent; strtod is the reader's side of the round trip.
  std::mt19937_64 rng(11);
  int checked = 0;
  for (int i = 0; i < 100000; ++i) {
    const std::uint64_t bits = rng();
    double value = 0.0;
    static_assert(sizeof value == sizeof bits);
    std::memcpy(&value, &bits, sizeof value);
    if (!std::isfinite(value)) continue;
    const std::string text = FormatNumber(value);
    EXPECT_EQ(std::strtod(text.c_str(), nullptr), value) << text;
    ++checked;
  }
  EXPECT_GT(checked, 99000);
}

TEST(Format, CsvFieldQuotesOnlyWhatNeedsIt) {
  EXPECT_EQ(CsvField("c1-waves"), "c1-waves");
  EXPECT_EQ(CsvField(""), "");
  EXPECT_EQ(CsvField("swing angle beyond 1.45 rad (divergence)"),
            "swing angle beyond 1.45 rad (divergence)");
  // A comma, a quote or a newline: the field in double quotes, inner quotes doubled.
  EXPECT_EQ(CsvField("u_cmd = [1, 2]"), "\"u_cmd = [1, 2]\"");
  EXPECT_EQ(CsvField("say \"hi\""), "\"say \"\"hi\"\"\"");
  EXPECT_EQ(CsvField("\""), "\"\"\"\"");
  EXPECT_EQ(CsvField("two\nlines"), "\"two\nlines\"");
  EXPECT_EQ(CsvField("a,\"b\"\nc"), "\"a,\"\"b\"\"\nc\"");
}

}  // namespace
}  // namespace cranebench
