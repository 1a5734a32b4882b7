// Which kind of cranebench file a JSON document is, by its top-level keys, for the messages given
// when a file of one kind is where another belongs (a gain set given as a scenario, a scenario
// extending a sweep, a tune naming a scenario as its gains, an old metrics.json in a folder of
// scenarios). Each kind has keys no other kind has (a gain set's "lambda1", a sweep's "axes", a
// tune's "training", a metrics file's "runs"); "description", "extends", "gains", "controllers",
// "set" and "integrator" are shared and say nothing. The one place the kinds are told apart:
// every loader asks here.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "json/json_document.hpp"

namespace cranebench {

enum class DocumentKind { kUnknown, kScenario, kGainSet, kSweep, kTune, kMetrics };

// "a scenario", "a gain set", "a sweep file", "a tune file", "a metrics file".
std::string_view KindName(DocumentKind kind);

// The top-level keys that only files of that kind have (none for kUnknown).
const std::vector<std::string_view>& KindKeys(DocumentKind kind);

// The kind whose own keys are the most among `keys`; kUnknown when none is there or two kinds tie.
DocumentKind RecognizeKind(const std::vector<std::string>& keys);
// The same for the members of a JSON object (kUnknown for anything else).
DocumentKind RecognizeKind(const nlohmann::json& document);

// When `keys` say another kind than `expected`: "a gain set, not a scenario: give it with
// --gains ...", saying where a file of that kind goes. nullopt when they say `expected` or nothing.
std::optional<std::string> OtherKind(const std::vector<std::string>& keys, DocumentKind expected);
std::optional<std::string> OtherKind(const nlohmann::json& document, DocumentKind expected);

// OtherKind for the file `file` as `document` shows it: all of its top-level members when `file`
// is the loaded one, else the top-level members that `file` set there (a parent in its extends
// chain).
std::optional<std::string> OtherKind(const JsonDocument& document, const std::string& file,
                                     DocumentKind expected);

// `error` with " (this looks like <OtherKind>)" appended when the file it names is of another kind
// than `expected` (its file as seen in `document`); else `error` as it is.
InputError WithKindHint(const InputError& error, const JsonDocument& document,
                        DocumentKind expected);

}  // namespace cranebench
