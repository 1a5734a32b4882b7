// Sweep files: a base scenario (or several), a controller list and axes that vary any scenario
// value by JSON pointer, read and expanded into points here; run by harness/batch/sweep.hpp, stored
// by output/sweep_store.hpp.
//
// Sweep file (strict: unknown keys, wrong types and bad values are InputErrors naming the file,
// the JSON pointer and the reason; `extends` works as for scenarios):
//   { "description": "...",
//     "base": "c1-waves" | "my.json" | [..],  // shipped name, or path relative to the sweep file
//     "set": ["/simulation/duration_s=20"],   // fixed --set overrides of every point (optional)
//     "integrator": {..} | "scenario",        // optional: default the fast path (erk, see
//                                             // SweepDefaultIntegrator); "scenario": each base's
//     "controllers": ["proposed-asmc", ..],   // optional: default each base's own list
//     "gains": "retuned",                     // optional: default each base's own gain set
//     "seed": 1, "mode": "grid" | "zip",      // optional: 1, "grid"
//     "axes": [ { "name": "mass",             // optional label (default: the first pointer)
//                 "pointer": "/plant/payload_mass_kg"  |  "pointers": [..],
//                 "operation": "set" | "scale",  // optional: "scale" multiplies the base value
//                 "values": [..] | "linspace": [start, stop, n] |
//                 "random": { "distribution": "uniform" | "log-uniform", "low", "high",
//                             | "normal", "mean", "std",   "samples": n } } ] }
//
// Points. Grid and linspace axes are grid axes; random axes draw one value per point.
//   grid: point = (base b, grid combination g, replicate r), index p = (b·G + g)·S + r, where G is
//         the product of the grid axis sizes (first axis slowest) and S the `samples` of the
//         random axes (all random axes must agree; 1 without random axes).
//   zip:  every axis has the same length n (random: samples); point (b, i) takes the i-th value
//         of each axis, p = b·n + i.
// A point's overrides are "/simulation/integrator=<the sweep's integrator>" (unless "scenario"),
// the sweep's `set`, then "<pointer>=<value>" for each pointer of each
// axis (for "scale": the base's value times the axis value). Its name is "p" + index, zero-padded
// to at least 4 digits ("p0007"); its runs are named "<base>.<point name>".
//
// Random draws are platform independent: the generator of point p, axis a is
// StreamGenerator(seed, p, a) of core/random.hpp, and the uniform, log-uniform and normal draws are
// that module's.
#pragma once

#include <concepts>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include <nlohmann/json.hpp>

#include "controllers/controller.hpp"
#include "core/error.hpp"
#include "core/fields.hpp"
#include "json/json_document.hpp"
#include "json/json_reader.hpp"
#include "scenarios/reader/integrator_presets.hpp"
#include "scenarios/reader/scenario.hpp"

namespace cranebench {

enum class AxisOperation { kSet, kScale };
enum class Distribution { kUniform, kLogUniform, kNormal };

struct RandomAxis {
  Distribution distribution = Distribution::kUniform;
  double low = 0.0, high = 0.0;      // uniform, log-uniform (0 < low for log-uniform)
  double mean = 0.0, std_dev = 0.0;  // normal
  std::size_t samples = 0;
};

struct SweepAxis {
  std::string name;                   // label in outputs; unique within the sweep
  std::vector<std::string> pointers;  // RFC 6901 pointers into the scenario document
  AxisOperation operation = AxisOperation::kSet;
  std::vector<nlohmann::json> values;  // grid axis: the values, in order
  std::optional<RandomAxis> random;    // random axis: drawn per point
  bool is_random() const { return random.has_value(); }
};

inline constexpr FieldChoice kAxisOperationNames[] = {
    {"set", static_cast<int>(AxisOperation::kSet)},
    {"scale", static_cast<int>(AxisOperation::kScale)}};

// The scalar keys of an axis (core/fields.hpp); its pointers, name and values are structural
// (ReadAxis in sweep_file.cpp, the schema's structure in cli/sweep_schema_structure.cpp).
template <class Self, class Visitor>
requires std::same_as<std::remove_const_t<Self>, SweepAxis>
void VisitFields(Self& a, Visitor&& visit) {
  visit(Field("operation",
              "set: write the value; scale: write the base's value at each pointer times the "
              "axis value")
            .Names(kAxisOperationNames),
        a.operation);
}

struct SweepBase {
  std::string ref;  // as written in the sweep file
  std::filesystem::path path;
  std::string name;                     // file stem; unique within the sweep
  nlohmann::json resolved;              // the scenario document after extends and the sweep's `set`
  std::vector<ControlLaw> controllers;  // the sweep's list, else the scenario's own
  std::string scenario_hash;            // FNV-1a 64 of the resolved document
  std::string gains_hash;               // FNV-1a 64 of the resolved gain set
};

enum class SweepMode { kGrid, kZip };

inline constexpr FieldChoice kSweepModeNames[] = {{"grid", static_cast<int>(SweepMode::kGrid)},
                                                  {"zip", static_cast<int>(SweepMode::kZip)}};

// The scalar keys of a sweep file's top level as written (LoadSweep copies them into the
// SweepDefinition); the rest of the file is structural.
struct SweepFileSettings {
  std::int64_t seed = 1;
  SweepMode mode = SweepMode::kGrid;
};

template <class Self, class Visitor>
requires std::same_as<std::remove_const_t<Self>, SweepFileSettings>
void VisitFields(Self& s, Visitor&& visit) {
  visit(Field("seed", "the seed of the random axes").Unit("-").Range(NonNegative()), s.seed);
  visit(Field("mode",
              "grid: the Cartesian product of the grid axes, each point repeated `samples` times "
              "for the random axes; zip: point i takes the i-th value of every axis")
            .Names(kSweepModeNames),
        s.mode);
}

struct SweepDefinition {
  std::string file;  // the sweep file as given
  std::string description;
  std::vector<SweepBase> bases;
  std::vector<std::string> set;  // fixed overrides
  std::string gains_ref;         // as written (empty: each base's own gain set)
  std::string gains;             // what RunBatch gets: shipped name or resolved path
  std::vector<SweepAxis> axes;
  std::uint64_t seed = 1;
  SweepMode mode = SweepMode::kGrid;
  // The integrator section every point runs on (null: each base's own), also the first of `set`,
  // and where it came from, in words for the command's output ("the sweep default (...)", "the
  // sweep file's", "each base's own").
  nlohmann::json integrator;
  std::string integrator_note;
};

// Where a sweep's integrator goes in every point's scenario.
inline constexpr const char* kIntegratorPointer = "/simulation/integrator";

// The rule by which a file of batch work (a sweep, a tune) picks the integrator of every scenario
// it runs, read from its "integrator" member: absent, the fast path (SweepDefaultIntegrator);
// "scenario", each scenario's own (null); an object, that integrator section. `note` says which,
// in words for the command's output ("the sweep default (...)", "the tune file's", "each base's
// own (...)"); `file_kind` is "sweep" or "tune", `each` what the file runs ("base", "training
// scenario").
struct IntegratorRule {
  nlohmann::json integrator;  // null: each scenario's own
  std::string note;
};
// A non-empty `preset` (`--integrator NAME`) overrides the file's choice, which is still checked.
IntegratorRule ReadIntegratorRule(JsonReader& root, const JsonDocument& doc,
                                  std::string_view file_kind, std::string_view each,
                                  std::string_view preset = {});

// The "set" overrides of a file of batch work (empty when absent), each checked as an assignment
// (CheckSetOverride): a malformed one is an InputError at its own pointer, "/set/0: expected
// /json/pointer=value, got 'x'".
std::vector<std::string> ReadSetOverrides(JsonReader& root, const JsonDocument& doc);

// A scenario named by a file of batch work at `pointer` of `doc`: a shipped name ("c1-waves"),
// anything with a '/' or a ".json" suffix a path relative to the folder of the file that set it
// (JsonDocument::DirectoryOf: a parent's entry from the parent's folder), which must exist. Throws
// InputError at that pointer.
std::filesystem::path ResolveScenarioFile(const std::string& ref, const JsonDocument& doc,
                                          const std::string& pointer);

// LoadScenario(path, set) for a scenario named by a file of batch work whose `set` overrides (the
// integrator's first when `integrator_first`) apply to it: an error caused by an override is named
// where the file writes it ("/set/1", "/integrator/relative_tolerance"), with `context` ("base
// 'c1-waves'") in the reason; an error of the scenario itself passes through.
Scenario LoadScenarioWithSet(const std::filesystem::path& path, const std::vector<std::string>& set,
                             bool integrator_first, const JsonDocument& doc,
                             const std::string& context);

// Reads and validates a sweep file (every base loads with the `set` overrides, every axis pointer
// resolves in every base, values of "scale" axes are numbers). Throws InputError.
// `integrator_preset`: `--integrator NAME`, which overrides the file's integrator.
SweepDefinition LoadSweep(const std::filesystem::path& path,
                          std::string_view integrator_preset = {});

struct SweepPoint {
  std::size_t index = 0;
  std::string name;                    // "p0007"
  std::size_t base = 0;                // into SweepDefinition::bases
  std::vector<nlohmann::json> values;  // one per axis (for "scale": the factor)
  std::vector<std::string> overrides;  // the --set strings of this point
};

// Every point of the sweep, in index order (see the top of this file).
std::vector<SweepPoint> ExpandSweep(const SweepDefinition& sweep);

// --shard K/N: the points with index mod N == K.
struct Shard {
  std::size_t index = 0, count = 1;
  bool Contains(std::size_t point) const { return point % count == index; }
  std::string ToString() const;
};
// "K/N" with 0 <= K < N; throws InputError("--shard", "", reason).
Shard ParseShard(std::string_view text);

// "p" and the index, zero-padded to at least four digits and to the digits of the last index
// (`total` − 1), so the names sort in point order.
std::string PointName(std::size_t index, std::size_t total);

// A point's scenario, its gain set loaded too (RunBatch loads it again, with the same inputs):
// every input error of the point surfaces here.
Scenario LoadPointScenario(const SweepDefinition& sweep, const SweepBase& base,
                           const std::vector<std::string>& overrides);

// The message of a LoadScenario error caused by one of `overrides`: "pointer: reason" when the
// error is at an overridden value (whichever file the loader names), else the whole message.
std::string OverrideErrorText(const InputError& e, const std::vector<std::string>& overrides);

}  // namespace cranebench
