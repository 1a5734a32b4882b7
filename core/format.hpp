// Text formatting shared by every output: shortest round-trip doubles, CSV fields.
#pragma once

#include <string>
#include <type_traits>

namespace cranebench {

// "1.4", "-1", "1e-09", "nan", "inf": the shortest text that parses back to the same double.
std::string FormatNumber(double value);
// Integers as std::to_string writes them ("42", "-7").
template <typename T>
requires(std::is_integral_v<T> && !std::is_same_v<T, bool>) std::string FormatNumber(T value) {
  return std::to_string(value);
}

// One CSV field (RFC 4180): as is, or in double quotes with inner quotes doubled when it holds a
// comma, a quote or a newline.
std::string CsvField(const std::string& text);

}  // namespace cranebench
