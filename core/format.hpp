// Text formatting shared by every output: shortest round-trip doubles, CSV fields, content
// hashes.
#pragma once

#include <string>
#include <string_view>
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

// FNV-1a 64 of the bytes, as 16 lower-case hex digits: the identity of an input in the files that
// must match it on resume (a sweep's plan, a tune's log). Not a cryptographic hash.
std::string Fnv1a64Hex(std::string_view bytes);

}  // namespace cranebench
