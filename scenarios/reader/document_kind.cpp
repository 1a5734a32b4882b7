#include "scenarios/reader/document_kind.hpp"

#include <algorithm>

#include "controllers/controller.hpp"

namespace cranebench {
namespace {

struct KindEntry {
  DocumentKind kind;
  std::string_view name;
  std::string_view use;  // where a file of that kind goes instead
  // The keys of its loader (scenario.cpp, sweep_file.cpp, tune_file.cpp; a gain set's from its
  // field table; for metrics files the writer in output) that no other kind reads;
  // tests/scenarios check them against the schemas.
  std::vector<std::string_view> keys;
};

// The keys of a gain set: its table's (controllers/controller.hpp), sorted like the others.
std::vector<std::string_view> GainSetKeys() {
  std::vector<std::string_view> keys;
  const ControllerGains defaults;
  VisitFields(defaults, [&](const FieldSpec& spec, const auto&) { keys.push_back(spec.key); });
  std::sort(keys.begin(), keys.end());
  return keys;
}

const std::vector<KindEntry>& Kinds() {
  static const std::vector<KindEntry> kinds = {
      {DocumentKind::kScenario,
       "a scenario",
       "run it with `cranebench run`, or name it in a sweep's \"base\" or a tune's \"training\"",
       {"actuator", "disturbances", "gain_overrides", "initial", "metrics", "nominal", "plant",
        "reference", "sensors", "ship", "simulation"}},
      {DocumentKind::kGainSet, "a gain set",
       "give it with --gains, or name it in a \"gains\" member; `validate` reads a file as a gain "
       "set when it sits in a folder named gains/",
       GainSetKeys()},
      {DocumentKind::kSweep,
       "a sweep file",
       "run it with `cranebench sweep`, or name it in a tune's {\"training\": {\"sweep\": ...}}",
       {"axes", "base", "mode", "seed"}},
      {DocumentKind::kTune,
       "a tune file",
       "run it with `cranebench tune`",
       {"budget", "keys", "law", "objective", "search", "training"}},
      {DocumentKind::kMetrics,
       "a metrics file",
       "an output of cranebench, not an input",
       {"cranebench_version", "runs"}},
  };
  return kinds;
}

const KindEntry* Find(DocumentKind kind) {
  for (const KindEntry& entry : Kinds()) {
    if (entry.kind == kind) return &entry;
  }
  return nullptr;
}

std::vector<std::string> TopLevelKeys(const nlohmann::json& document) {
  std::vector<std::string> keys;
  if (!document.is_object()) return keys;
  for (const auto& item : document.items()) keys.push_back(item.key());
  return keys;
}

}  // namespace

std::string_view KindName(DocumentKind kind) {
  const KindEntry* entry = Find(kind);
  return entry ? entry->name : "a file of unknown kind";
}

const std::vector<std::string_view>& KindKeys(DocumentKind kind) {
  static const std::vector<std::string_view> kNone;
  const KindEntry* entry = Find(kind);
  return entry ? entry->keys : kNone;
}

DocumentKind RecognizeKind(const std::vector<std::string>& keys) {
  DocumentKind best = DocumentKind::kUnknown;
  std::size_t best_count = 0;
  bool tie = false;
  for (const KindEntry& entry : Kinds()) {
    const std::vector<std::string_view>& own = entry.keys;
    const auto count = static_cast<std::size_t>(
        std::count_if(keys.begin(), keys.end(), [&](const std::string& key) {
          return std::find(own.begin(), own.end(), key) != own.end();
        }));
    if (count > best_count) {
      best = entry.kind;
      best_count = count;
      tie = false;
    } else if (count == best_count && count > 0) {
      tie = true;
    }
  }
  return tie ? DocumentKind::kUnknown : best;
}

DocumentKind RecognizeKind(const nlohmann::json& document) {
  return RecognizeKind(TopLevelKeys(document));
}

std::optional<std::string> OtherKind(const std::vector<std::string>& keys, DocumentKind expected) {
  const DocumentKind kind = RecognizeKind(keys);
  if (kind == DocumentKind::kUnknown || kind == expected) return std::nullopt;
  return std::string(KindName(kind)) + ", not " + std::string(KindName(expected)) + ": " +
         std::string(Find(kind)->use);
}

std::optional<std::string> OtherKind(const nlohmann::json& document, DocumentKind expected) {
  return OtherKind(TopLevelKeys(document), expected);
}

std::optional<std::string> OtherKind(const JsonDocument& document, const std::string& file,
                                     DocumentKind expected) {
  if (file == document.file) return OtherKind(document.root, expected);
  std::vector<std::string> keys;
  for (const std::string& key : TopLevelKeys(document.root)) {
    // Set there at the same place: not a value patched in from elsewhere in that file (a
    // scenario's /gain_overrides/alpha is the gain set's /alpha).
    const std::string pointer = AppendPointer("", key);
    const SourceLocation location = document.LocationOf(pointer);
    if (location.file == file && location.pointer == pointer) keys.push_back(key);
  }
  return OtherKind(keys, expected);
}

InputError WithKindHint(const InputError& error, const JsonDocument& document,
                        DocumentKind expected) {
  // A --set error is about the document it was applied to.
  const std::string& file = error.file() == "--set" ? document.file : error.file();
  const std::optional<std::string> other = OtherKind(document, file, expected);
  if (!other) return error;
  return InputError(error.file(), error.pointer(),
                    error.reason() + " (this looks like " + *other + ")");
}

}  // namespace cranebench
