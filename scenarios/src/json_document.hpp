// The JSON input layer every user file goes through (scenarios, gain sets, sweep files): loading
// with limits and precise error locations, `extends` resolution, `--set` overrides, and a strict
// typed reader. It knows nothing about what the documents mean; the scenario loader maps them to
// structs through JsonReader.
//
// Every failure is an InputError(file, JSON pointer, reason); pointers follow RFC 6901
// ("~" is written "~0", "/" is written "~1").
//
// extends (docs/design.md#scenarios): a top-level "extends": "parent.json" (or a list, applied in order) names files
// relative to the extending file's directory. Resolution is RFC 7386 JSON merge patch:
//   resolved(F) = MergePatch(MergePatch(MergePatch({}, resolved(P1)), resolved(P2)) ..., F)
// where MergePatch(T, P) = P if P is not an object; otherwise, for each (k, v) in P: v null →
// delete T[k], else T[k] = MergePatch(T[k], v) (T becomes {} if it was not an object). So objects
// merge, arrays and scalars replace, null deletes. The top file goes through the same rule, which
// means a null member anywhere in an object is the same as an absent member. Two rules of the
// loader (MergeRules) refine it for members that mean something to another document:
//   - a patch member (a scenario's /gain_overrides) is itself a merge patch: below it a null is
//     kept, so the patches of an extends chain compose, MergePatch(MergePatch(G, P1), P2) =
//     MergePatch(G, Compose(P1, P2)), and the null deletes in the target (the gain set);
//   - a discriminator (/ship/model): a patch that changes its value replaces the object holding it
//     instead of merging into it, so the keys of the previous variant are dropped.
#pragma once

#include <array>
#include <charconv>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <initializer_list>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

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

// Shortest text that reads back to the same value ("0.1", "-1", "1e+300", "inf").
template <typename T>
std::string Fmt(T value) {
  static_assert(std::is_arithmetic_v<T>, "Fmt formats numbers");
  std::array<char, 64> buffer{};
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  return std::string(buffer.data(), result.ptr);
}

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

// Reads and parses one file, without resolving extends. Unreadable: "cannot open file: <strerror>";
// more than kMaxJsonFileBytes: "file is larger than 16 MiB".
nlohmann::json LoadJsonFile(const std::filesystem::path& path);

// Pointers (RFC 6901, absolute) to which the merge rules at the top of this file apply.
struct MergeRules {
  std::vector<std::string> patch_members;   // e.g. "/gain_overrides"
  std::vector<std::string> discriminators;  // e.g. "/ship/model"
};

// Where a value was set: the file (or "--set") and the pointer of the value in that file.
struct SourceLocation {
  std::string file;
  std::string pointer;
};

// A member that a null deleted (merge patch, --set): its key and where the null was written.
struct DeletedMember {
  std::string key;
  SourceLocation source;
};

// A resolved document and, for error messages, where each value came from.
struct JsonDocument {
  nlohmann::json root;
  std::string file;  // the file that was loaded, as given
  // pointer -> the last file (or "--set") that set the value at that pointer; a pointer not listed
  // inherits from its nearest listed ancestor.
  std::map<std::string, std::string, std::less<>> sources;
  // pointer (a key of `sources`) -> the pointer of that value in its source file, for values that
  // sit elsewhere there (a scenario's /gain_overrides/alpha patched onto a gain set's /alpha).
  // Not listed: the same pointer.
  std::map<std::string, std::string, std::less<>> source_pointers;
  MergeRules rules;  // the rules it was resolved with; ApplySetOverride follows them too
  // pointer -> the member a null deleted there (in a file of the chain, a --set or a patch), so
  // that JsonReader::Finish refuses a null for a key the reader does not know: a misspelt key is
  // an error even when its value is null.
  std::map<std::string, DeletedMember, std::less<>> deleted;

  // The file that set the value at `pointer` (falls back to `file`).
  const std::string& SourceOf(std::string_view pointer) const;
  // The file and the pointer in it of the value at `pointer`.
  SourceLocation LocationOf(std::string_view pointer) const;
};

// Maps a bare extends name (no ".json" suffix, no '/'), e.g. "c1-waves", to a shipped file; nullopt
// when the name is unknown.
using NamedResourceResolver =
    std::function<std::optional<std::filesystem::path>(std::string_view name)>;

struct LoadOptions {
  NamedResourceResolver resolve_name;  // empty: bare names are plain relative paths
  MergeRules rules;                    // empty: plain RFC 7386
};

// LoadJsonFile + extends resolution (see the top of this file). Errors on an extends entry name the
// file holding it and "/extends" (or "/extends/i" for a list):
//   "cannot open 'x.json': No such file or directory",
//   "cycle in extends: a.json -> b.json -> a.json", "extends chain deeper than 32 files",
//   "extends must be a file name or a list of file names, got number".
// The resolved root carries no "extends" member.
JsonDocument LoadJsonDocument(const std::filesystem::path& path, const LoadOptions& options = {});

// RFC 7386 MergePatch(document.root, patch) for a patch that is the member at `patch_pointer` of
// another resolved document (a scenario's "/gain_overrides"): `patch_sources` are that document's
// sources, and each value the patch sets is located at patch_pointer + its pointer in the file
// that set it (JsonDocument::LocationOf), so messages about it name the scenario, not the target.
void ApplyMergePatch(JsonDocument& document, const nlohmann::json& patch,
                     const std::map<std::string, std::string, std::less<>>& patch_sources,
                     const std::string& patch_pointer, const std::string& patch_file);

// `--set` override "/json/pointer=value" (split at the first '='). The value is JSON if it parses
// as JSON (1.4, true, [1,2], {"a":1}, "quoted"), else the plain string. It replaces the value at
// the pointer, may create a new member of an existing object, may replace an array element or
// append with "-", and a null value deletes an object member (merge-patch semantics). Errors are
// InputError("--set", pointer, reason): malformed pointer, missing parent ("'/plnt' does not exist
// (did you mean '/plant'?)"), parent that is a scalar, bad array index. Pointers and values longer
// than kMaxJsonFileBytes, and values deeper than kMaxJsonDepth, are refused.
void ApplySetOverride(nlohmann::json& document, std::string_view assignment);
// The same, records "--set" as the source of the value, and follows the document's MergeRules: a
// null below a patch member is kept (it deletes in the patch's target), and a value that changes
// a discriminator drops the other members of its object.
void ApplySetOverride(JsonDocument& document, std::string_view assignment);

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
  std::string String(std::string_view key);
  std::string String(std::string_view key, std::string default_value);
  // A string from `allowed`: "expected one of 'a', 'b', got 'c'".
  std::string Enum(std::string_view key, std::initializer_list<std::string_view> allowed);
  std::string Enum(std::string_view key, std::initializer_list<std::string_view> allowed,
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
