#include "json/json_reader.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <iterator>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <system_error>
#include <utility>
#include <vector>

#include "core/format.hpp"
#include "json/json_internal.hpp"

namespace cranebench {

using nlohmann::json;
using namespace json_internal;

struct JsonReaderState {
  struct Record {
    const json* object = nullptr;
    std::set<std::string, std::less<>> read;
    std::set<std::string, std::less<>> known;
  };

  const JsonDocument* document = nullptr;  // for provenance; null when built from a bare json
  std::string file;                        // the file that was loaded
  std::map<std::string, Record, std::less<>> records;

  Record& RecordFor(const std::string& pointer, const json& object) {
    Record& record = records[pointer];
    record.object = &object;
    return record;
  }
  SourceLocation LocationOf(std::string_view pointer) const {
    return document ? document->LocationOf(pointer) : SourceLocation{file, std::string(pointer)};
  }
  InputError ErrorAt(std::string_view pointer, std::string reason) const {
    SourceLocation location = LocationOf(pointer);
    return InputError(std::move(location.file), std::move(location.pointer), std::move(reason));
  }
};

JsonReader::JsonReader(const json& root, std::string file)
    : state_(std::make_shared<JsonReaderState>()), object_(&root) {
  state_->file = std::move(file);
  if (!root.is_object())
    throw ErrorAt("", "expected an object, got " + std::string(root.type_name()));
  state_->RecordFor(pointer_, root);
}

JsonReader::JsonReader(const JsonDocument& document)
    : state_(std::make_shared<JsonReaderState>()), object_(&document.root) {
  state_->document = &document;
  state_->file = document.file;
  if (!document.root.is_object()) {
    throw ErrorAt("", "expected an object, got " + std::string(document.root.type_name()));
  }
  state_->RecordFor(pointer_, document.root);
}

JsonReader::JsonReader(std::shared_ptr<JsonReaderState> state, std::string pointer,
                       const json& object)
    : state_(std::move(state)), pointer_(std::move(pointer)), object_(&object) {
  state_->RecordFor(pointer_, object);
}

InputError JsonReader::ErrorAt(const std::string& pointer, std::string reason) const {
  return state_->ErrorAt(pointer, std::move(reason));
}

InputError JsonReader::Error(std::string_view key, std::string reason) const {
  const std::string pointer = PointerTo(key);
  if (Has(key)) return state_->ErrorAt(pointer, std::move(reason));
  return InputError(state_->file, pointer, std::move(reason));
}

void JsonReader::Fail(std::string_view key, std::string reason) const {
  throw Error(key, std::move(reason));
}

void JsonReader::Fail(const ParameterError& error) const {
  // The field is a relative path of plain tokens ("lambda1/0"); a member that is present is named
  // where it was set, an absent one (a default that fails) in the loaded file.
  std::string pointer = pointer_;
  const json* value = object_;
  const std::string& field = error.field();
  std::size_t start = 0;
  for (;;) {
    const std::size_t slash = field.find('/', start);
    const std::string token =
        field.substr(start, slash == std::string::npos ? std::string::npos : slash - start);
    pointer = AppendPointer(pointer, token);
    if (value != nullptr && value->is_object()) {
      const auto it = value->find(token);
      value = it == value->end() ? nullptr : &*it;
    } else if (value != nullptr && value->is_array()) {
      const std::optional<std::size_t> index = ArrayIndex(token);
      value = index && *index < value->size() ? &(*value)[*index] : nullptr;
    } else {
      value = nullptr;
    }
    if (slash == std::string::npos) break;
    start = slash + 1;
  }
  if (value == nullptr) throw InputError(state_->file, pointer, error.reason());
  throw state_->ErrorAt(pointer, error.reason());
}

bool JsonReader::Has(std::string_view key) const {
  Known(key);
  return object_->find(key) != object_->end();
}

std::vector<std::string> JsonReader::Keys() const {
  std::vector<std::string> keys;
  for (const auto& item : object_->items()) keys.push_back(item.key());
  return keys;
}

void JsonReader::Known(std::string_view key) const {
  state_->records[pointer_].known.emplace(key);
}

void JsonReader::Skip(std::string_view key) {
  Take(key);
}

const json* JsonReader::Take(std::string_view key) {
  JsonReaderState::Record& record = state_->records[pointer_];
  record.known.emplace(key);
  const auto it = object_->find(key);
  if (it == object_->end()) return nullptr;
  record.read.emplace(key);
  return &*it;
}

const json& JsonReader::TakeRequired(std::string_view key) {
  const json* value = Take(key);
  if (value == nullptr) {
    throw InputError(state_->file, pointer_, "missing required key " + Quote(key));
  }
  return *value;
}

double JsonReader::ToNumber(const json& value, const std::string& pointer) const {
  if (!value.is_number())
    throw ErrorAt(pointer, "expected a number, got " + std::string(value.type_name()));
  const double number = value.get<double>();
  // Unreachable from ParseJson (it refuses 1e400), possible for documents built in code.
  if (!std::isfinite(number))
    throw ErrorAt(pointer, "expected a finite number, got " + FormatNumber(number));
  return number;
}

double JsonReader::Number(std::string_view key) {
  return ToNumber(TakeRequired(key), PointerTo(key));
}

double JsonReader::Number(std::string_view key, double default_value) {
  const json* value = Take(key);
  return value ? ToNumber(*value, PointerTo(key)) : default_value;
}

std::int64_t JsonReader::ReadInteger(std::string_view key, std::int64_t min, std::int64_t max) {
  const json& value = TakeRequired(key);
  const std::string pointer = PointerTo(key);
  const std::string range = "[" + FormatNumber(min) + ", " + FormatNumber(max) + "]";
  if (!value.is_number())
    throw ErrorAt(pointer, "expected an integer, got " + std::string(value.type_name()));
  if (value.is_number_unsigned()) {
    const auto number = value.get<std::uint64_t>();
    if (number > static_cast<std::uint64_t>(max)) {
      throw ErrorAt(pointer, "expected an integer in " + range + ", got " + FormatNumber(number));
    }
    return static_cast<std::int64_t>(number);
  }
  if (value.is_number_integer()) {
    const auto number = value.get<std::int64_t>();
    if (number < min || number > max) {
      throw ErrorAt(pointer, "expected an integer in " + range + ", got " + FormatNumber(number));
    }
    return number;
  }
  const double number = value.get<double>();
  if (!std::isfinite(number) || number != std::trunc(number)) {
    throw ErrorAt(pointer, "expected an integer, got " + FormatNumber(number));
  }
  // Compare in double: both bounds are exact or rounded outward enough for int64 limits.
  if (number < static_cast<double>(min) || number > static_cast<double>(max) ||
      number >= 9223372036854775808.0) {
    throw ErrorAt(pointer, "expected an integer in " + range + ", got " + FormatNumber(number));
  }
  return static_cast<std::int64_t>(number);
}

bool JsonReader::Bool(std::string_view key) {
  const json& value = TakeRequired(key);
  if (!value.is_boolean()) {
    throw ErrorAt(PointerTo(key), "expected a boolean, got " + std::string(value.type_name()));
  }
  return value.get<bool>();
}

bool JsonReader::Bool(std::string_view key, bool default_value) {
  return Has(key) ? Bool(key) : (Known(key), default_value);
}

std::optional<double> JsonReader::NumberOrNull(std::string_view key) {
  const json& value = TakeRequired(key);
  if (value.is_null()) return std::nullopt;
  if (!value.is_number()) {
    throw ErrorAt(PointerTo(key),
                  "expected a number or null, got " + std::string(value.type_name()));
  }
  return value.get<double>();
}

std::optional<std::string> JsonReader::StringOrNull(std::string_view key) {
  const json& value = TakeRequired(key);
  if (value.is_null()) return std::nullopt;
  if (!value.is_string()) {
    throw ErrorAt(PointerTo(key),
                  "expected a string or null, got " + std::string(value.type_name()));
  }
  return value.get<std::string>();
}

std::string JsonReader::String(std::string_view key) {
  const json& value = TakeRequired(key);
  if (!value.is_string()) {
    throw ErrorAt(PointerTo(key), "expected a string, got " + std::string(value.type_name()));
  }
  return value.get<std::string>();
}

std::string JsonReader::String(std::string_view key, std::string default_value) {
  return Has(key) ? String(key) : (Known(key), std::move(default_value));
}

std::string JsonReader::Enum(std::string_view key,
                             std::initializer_list<std::string_view> allowed) {
  return Enum(key, std::span<const std::string_view>(allowed.begin(), allowed.size()));
}

std::string JsonReader::Enum(std::string_view key, std::initializer_list<std::string_view> allowed,
                             std::string_view default_value) {
  return Enum(key, std::span<const std::string_view>(allowed.begin(), allowed.size()),
              default_value);
}

std::string JsonReader::Enum(std::string_view key, std::span<const std::string_view> allowed) {
  std::string value = String(key);
  if (std::find(allowed.begin(), allowed.end(), value) != allowed.end()) return value;
  std::string list;
  for (const std::string_view choice : allowed) list += (list.empty() ? "" : ", ") + Quote(choice);
  throw ErrorAt(PointerTo(key),
                "expected one of " + list + ", got " + Quote(value) + Suggestion(value, allowed));
}

std::string JsonReader::Enum(std::string_view key, std::span<const std::string_view> allowed,
                             std::string_view default_value) {
  return Has(key) ? Enum(key, allowed) : (Known(key), std::string(default_value));
}

std::vector<double> JsonReader::Numbers(std::string_view key) {
  const json& value = TakeRequired(key);
  const std::string pointer = PointerTo(key);
  if (!value.is_array()) {
    throw ErrorAt(pointer, "expected an array of numbers, got " + std::string(value.type_name()));
  }
  std::vector<double> numbers;
  numbers.reserve(value.size());
  for (std::size_t i = 0; i < value.size(); ++i) {
    numbers.push_back(ToNumber(value[i], AppendPointer(pointer, i)));
  }
  return numbers;
}

std::vector<double> JsonReader::Numbers(std::string_view key, std::size_t size) {
  const json& value = TakeRequired(key);
  const std::string expected = "expected an array of " + std::to_string(size) + " numbers";
  if (!value.is_array())
    throw ErrorAt(PointerTo(key), expected + ", got " + std::string(value.type_name()));
  if (value.size() != size) {
    throw ErrorAt(PointerTo(key), expected + ", got " + std::to_string(value.size()) +
                                      (value.size() == 1 ? " element" : " elements"));
  }
  return Numbers(key);
}

std::vector<std::string> JsonReader::Strings(std::string_view key) {
  const json& value = TakeRequired(key);
  const std::string pointer = PointerTo(key);
  if (!value.is_array()) {
    throw ErrorAt(pointer, "expected an array of strings, got " + std::string(value.type_name()));
  }
  std::vector<std::string> strings;
  strings.reserve(value.size());
  for (std::size_t i = 0; i < value.size(); ++i) {
    if (!value[i].is_string()) {
      throw ErrorAt(AppendPointer(pointer, i),
                    "expected a string, got " + std::string(value[i].type_name()));
    }
    strings.push_back(value[i].get<std::string>());
  }
  return strings;
}

JsonReader JsonReader::Object(std::string_view key) {
  const json& value = TakeRequired(key);
  if (!value.is_object()) {
    throw ErrorAt(PointerTo(key), "expected an object, got " + std::string(value.type_name()));
  }
  return JsonReader(state_, PointerTo(key), value);
}

std::optional<JsonReader> JsonReader::OptionalObject(std::string_view key) {
  if (!Has(key)) {
    Known(key);
    return std::nullopt;
  }
  return Object(key);
}

std::vector<JsonReader> JsonReader::Objects(std::string_view key) {
  const json& value = TakeRequired(key);
  const std::string pointer = PointerTo(key);
  if (!value.is_array()) {
    throw ErrorAt(pointer, "expected an array of objects, got " + std::string(value.type_name()));
  }
  std::vector<JsonReader> readers;
  readers.reserve(value.size());
  for (std::size_t i = 0; i < value.size(); ++i) {
    const std::string element = AppendPointer(pointer, i);
    if (!value[i].is_object()) {
      throw ErrorAt(element, "expected an object, got " + std::string(value[i].type_name()));
    }
    readers.push_back(JsonReader(state_, element, value[i]));
  }
  return readers;
}

const json& JsonReader::Raw(std::string_view key) {
  return TakeRequired(key);
}

double JsonReader::Positive(std::string_view key, double value) const {
  if (!(value > 0)) Fail(key, "must be > 0, got " + FormatNumber(value));
  return value;
}

double JsonReader::NonNegative(std::string_view key, double value) const {
  if (!(value >= 0)) Fail(key, "must be >= 0, got " + FormatNumber(value));
  return value;
}

double JsonReader::InRange(std::string_view key, double value, double min, double max) const {
  if (!(value >= min && value <= max)) {
    Fail(key, "must be in [" + FormatNumber(min) + ", " + FormatNumber(max) + "], got " +
                  FormatNumber(value));
  }
  return value;
}

void JsonReader::Require(bool condition, std::string_view key, std::string_view reason) const {
  if (!condition) Fail(key, std::string(reason));
}

void JsonReader::Finish() const {
  const auto& records = state_->records;
  std::optional<std::string> first_pointer;
  std::string first_reason;
  for (auto it = records.lower_bound(pointer_); it != records.end(); ++it) {
    if (!IsSameOrBelow(it->first, pointer_)) {
      if (it->first.compare(0, pointer_.size(), pointer_) == 0) continue;  // e.g. "/ab" after "/a"
      break;
    }
    const JsonReaderState::Record& record = it->second;
    for (const auto& item : record.object->items()) {
      if (record.read.count(item.key()) != 0) continue;
      std::string pointer = AppendPointer(it->first, item.key());
      if (!first_pointer || pointer < *first_pointer) {
        first_pointer = std::move(pointer);
        first_reason = "unknown key " + Quote(item.key()) + Suggestion(item.key(), record.known);
      }
      break;  // items() is sorted: later members of this object come after this one
    }
  }
  // A null for a key this reader does not know deleted nothing a loader would read: a typo.
  std::optional<SourceLocation> null_at;  // where that null was written
  static const std::map<std::string, DeletedMember, std::less<>> kNone;
  for (const auto& [pointer, member] : state_->document ? state_->document->deleted : kNone) {
    const std::string_view parent = std::string_view(pointer).substr(0, pointer.rfind('/'));
    const auto record = records.find(parent);
    if (!IsSameOrBelow(parent, pointer_) || record == records.end() ||
        record->second.known.count(member.key) != 0) {
      continue;
    }
    if (!first_pointer || pointer < *first_pointer) {
      first_pointer = pointer;
      first_reason =
          "unknown key " + Quote(member.key) + Suggestion(member.key, record->second.known);
      null_at = member.source;
    }
  }
  if (null_at) throw InputError(null_at->file, null_at->pointer, first_reason);
  if (first_pointer) throw state_->ErrorAt(*first_pointer, first_reason);
}

}  // namespace cranebench
