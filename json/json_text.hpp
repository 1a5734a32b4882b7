// The JSON text layer every user file goes through (scenarios, gain sets, sweep files, baselines):
// strict parsing with limits and precise error locations, and RFC 6901 pointers ("~" is written
// "~0", "/" is written "~1"). Every failure is an InputError(file, JSON pointer, reason).
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <utility>

#include <nlohmann/json.hpp>

#include "core/error.hpp"

namespace cranebench {

// Hostile-input limits: a larger file or a deeper document is refused before it can exhaust memory
// or the stack of the recursive algorithms (merge patch, dump, the reader).
inline constexpr std::size_t kMaxJsonFileBytes = std::size_t{16} << 20;  // 16 MiB
inline constexpr int kMaxJsonDepth = 64;  // nested objects/arrays; the top-level value is 1
// Values (objects, arrays, strings, numbers, ...) in one document: a 16 MiB file of "{}," would
// otherwise take ~2 GB as a DOM and its readers.
inline constexpr std::size_t kMaxJsonValues = 1'000'000;
inline constexpr int kMaxExtendsDepth = 32;  // files above the loaded one in an extends chain

// RFC 6901 pointers.
std::string EscapePointerToken(std::string_view token);
std::string AppendPointer(std::string_view pointer, std::string_view key);
std::string AppendPointer(std::string_view pointer, std::size_t index);

// Parses strict JSON text (no comments, no NaN/Infinity, no duplicate keys, depth and number range
// checked). Errors name `file` and, where the text is at fault, "line L, column C" (1-based,
// columns counted in characters): "malformed JSON at line 3, column 14: <parser message>",
// "duplicate key 'a' at line 2, column 3" (pointer to the key),
// "JSON nested deeper than 64 levels at line 1, column 65" (pointer of the container too deep),
// "more than 1000000 JSON values in one document" (pointer of the first value over).
nlohmann::json ParseJson(std::string_view text, const std::string& file);

// Appends `key` to an ordered_json object whose keys the caller knows to be new (e.g. the metric
// names of one run, unique by construction), in O(1): operator[] searches the object's members
// first, so building an object of n members with it costs O(n²) (20,000 metric windows, 240,000
// names: tens of seconds).
inline void AppendNewMember(nlohmann::ordered_json& object, std::string key,
                            nlohmann::ordered_json value) {
  if (object.is_null()) object = nlohmann::ordered_json::object();
  using Members = nlohmann::ordered_json::object_t::Container;
  static_cast<Members&>(object.get_ref<nlohmann::ordered_json::object_t&>())
      .emplace_back(std::move(key), std::move(value));
}

// Reads and parses one file, without resolving extends. Unreadable: "cannot open file: <strerror>";
// more than kMaxJsonFileBytes: "file is larger than 16 MiB".
nlohmann::json LoadJsonFile(const std::filesystem::path& path);

// The bytes of a user file that is not JSON (a ship-motion CSV record), read as the JSON files are:
// non-blocking, regular files only, at most `max_bytes`. Throws InputError(path, "", reason):
// "cannot open file: not a regular file (a FIFO or pipe)", "file is larger than 64 MiB".
std::string ReadUserFile(const std::filesystem::path& path, std::size_t max_bytes);

}  // namespace cranebench
