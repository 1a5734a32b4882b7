// Strict typed access to a JSON document: every member read is checked (type, range) and marked,
// and a member never read is an "unknown key" error with a suggestion, so the loader's reads are
// the key table of the file format.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "json/json_document.hpp"

namespace cranebench {

struct JsonReaderState;  // shared by a reader and the readers of its sub-objects

// Strict typed access to one JSON object, tracking the pointer and the file for messages.
//
//   JsonReader root(document);               // or JsonReader(json, "file.json")
//   JsonReader plant = root.Object("plant");
//   double m = plant.Positive("payload_mass_kg", plant.Number("payload_mass_kg", 0.73));
//   double l = plant.Number("rope_length_m");   // required
//   root.Finish();  // first member never read anywhere below root: "unknown key 'pay_load'"
//
// Every accessor marks the member as read; Finish() on a reader checks its object and every
// sub-object reached through it. Messages: "missing required key 'rope_length_m'" (pointer of the
// object, file that was loaded), "expected a number, got string" (pointer and source of the
// member), "unknown key 'pay_load_mass_kg' (did you mean 'payload_mass_kg'?)", "must be > 0, got
// -1". The document must outlive the reader. Readers are cheap handles; copies share the
// read-state.
class JsonReader {
 public:
  // `root` must be an object ("expected an object, got array"); every message names `file`.
  JsonReader(const nlohmann::json& root, std::string file);
  // Messages name the source of each value (JsonDocument::SourceOf).
  explicit JsonReader(const JsonDocument& document);
  // The reader points into the document: a temporary would dangle.
  JsonReader(const nlohmann::json&& root, std::string file) = delete;
  explicit JsonReader(const JsonDocument&& document) = delete;

  const std::string& pointer() const { return pointer_; }
  const nlohmann::json& value() const { return *object_; }
  std::string PointerTo(std::string_view key) const { return AppendPointer(pointer_, key); }

  // Presence and iteration; neither marks members as read. Has marks `key` as known (for the
  // suggestions, and a null may delete it, see Finish).
  bool Has(std::string_view key) const;
  std::vector<std::string> Keys() const;
  // Marks a member as read without interpreting it (e.g. "description").
  void Skip(std::string_view key);

  // Finite double; JSON integers are accepted.
  double Number(std::string_view key);
  double Number(std::string_view key, double default_value);
  // An integral JSON number (2.0 is accepted, 2.5 is not) that fits in T.
  template <typename T = std::int64_t>
  T Integer(std::string_view key) {
    static_assert(std::is_integral_v<T> && !std::is_same_v<T, bool>, "use Bool for booleans");
    return static_cast<T>(ReadInteger(key, IntegerMin<T>(), IntegerMax<T>()));
  }
  template <typename T = std::int64_t>
  T Integer(std::string_view key, T default_value) {
    return Has(key) ? Integer<T>(key) : (Known(key), default_value);
  }
  bool Bool(std::string_view key);
  bool Bool(std::string_view key, bool default_value);
  // Required members that may be null (written by cranebench for "never" / "none"): nullopt then.
  std::optional<double> NumberOrNull(std::string_view key);       // "expected a number or null"
  std::optional<std::string> StringOrNull(std::string_view key);  // "expected a string or null"
  std::string String(std::string_view key);
  std::string String(std::string_view key, std::string default_value);
  // A string from `allowed`: "expected one of 'a', 'b', got 'c'".
  std::string Enum(std::string_view key, std::initializer_list<std::string_view> allowed);
  std::string Enum(std::string_view key, std::initializer_list<std::string_view> allowed,
                   std::string_view default_value);
  // The same with the names of a table (core/fields.hpp's FieldChoice lists).
  std::string Enum(std::string_view key, std::span<const std::string_view> allowed);
  std::string Enum(std::string_view key, std::span<const std::string_view> allowed,
                   std::string_view default_value);
  // Arrays of finite numbers: free size, exact size, compile-time size.
  std::vector<double> Numbers(std::string_view key);
  std::vector<double> Numbers(std::string_view key, std::size_t size);
  template <std::size_t N>
  std::array<double, N> NumberArray(std::string_view key) {
    const std::vector<double> values = Numbers(key, N);
    std::array<double, N> out{};
    for (std::size_t i = 0; i < N; ++i) out[i] = values[i];
    return out;
  }
  std::vector<std::string> Strings(std::string_view key);
  // Nested objects.
  JsonReader Object(std::string_view key);
  std::optional<JsonReader> OptionalObject(std::string_view key);
  // An array whose elements are all objects (pointers "/key/0", "/key/1", ...).
  std::vector<JsonReader> Objects(std::string_view key);
  // The raw member, for values passed through uninterpreted (required).
  const nlohmann::json& Raw(std::string_view key);

  // Range checks on a value read from `key`; they return the value so they can wrap the read.
  double Positive(std::string_view key, double value) const;     // "must be > 0, got -1"
  double NonNegative(std::string_view key, double value) const;  // "must be >= 0, got -1"
  double InRange(std::string_view key, double value, double min,
                 double max) const;  // "must be in [0, 1], got 2"
  void Require(bool condition, std::string_view key, std::string_view reason) const;

  // The error for `key` of this object (pointer of the member, file that set it, or the loaded file
  // when the member is absent).
  InputError Error(std::string_view key, std::string reason) const;
  [[noreturn]] void Fail(std::string_view key, std::string reason) const;
  // A struct's Validate() failure, mapped onto the member named by its field ("lambda1/0" is the
  // pointer <this>/lambda1/0), named in the file that set that member.
  [[noreturn]] void Fail(const ParameterError& error) const;

  // Throws for the first member (in pointer order) of this object or any sub-object reached through
  // it that was never read, or that a null deleted without being a key the reader knows (asked
  // for by an accessor or Has): "unknown key 'pay_load'", named where the null was written.
  void Finish() const;

 private:
  JsonReader(std::shared_ptr<JsonReaderState> state, std::string pointer,
             const nlohmann::json& object);

  template <typename T>
  static constexpr std::int64_t IntegerMin() {
    return std::is_signed_v<T> ? static_cast<std::int64_t>(std::numeric_limits<T>::min()) : 0;
  }
  template <typename T>
  static constexpr std::int64_t IntegerMax() {
    constexpr auto kMax = static_cast<std::uint64_t>(std::numeric_limits<T>::max());
    constexpr auto kInt64Max = static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max());
    return static_cast<std::int64_t>(kMax < kInt64Max ? kMax : kInt64Max);
  }

  // Marks `key` as known (for suggestions) and read; returns the member or nullptr.
  const nlohmann::json* Take(std::string_view key);
  const nlohmann::json& TakeRequired(std::string_view key);
  void Known(std::string_view key) const;
  std::int64_t ReadInteger(std::string_view key, std::int64_t min, std::int64_t max);
  double ToNumber(const nlohmann::json& value, const std::string& pointer) const;
  InputError ErrorAt(const std::string& pointer, std::string reason) const;

  std::shared_ptr<JsonReaderState> state_;
  std::string pointer_;
  const nlohmann::json* object_;
};

}  // namespace cranebench
