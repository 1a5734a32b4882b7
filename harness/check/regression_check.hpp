// `cranebench check`: compares a metrics.json against a committed baseline with per-metric
// tolerances, for CI gating.
//
// Baseline file (results/baseline.json):
//   { "description": "...", "command": "how it was made",
//     "tolerances": { "default": {"abs": 1e-9, "rel": 1e-3},
//                     "rules": [ {"match": "chattering_", "abs": 0, "rel": 0.5}, ... ] },
//     "runs": [ {"scenario", "controller", "gains", "status", "metrics": {name: number|null}} ] }
// A rule applies when `match` is a substring of "<scenario>/<controller>/<gains>:<metric>" (first
// matching rule wins, else the default), so a rule can name a metric, a controller or both. A
// metric passes when both values are null, or both are numbers with |a − b| ≤ abs + rel·|b|.
// null vs number is a regression either way ("never" appearing or disappearing). A different
// status is a regression; so is a run or a metric present in one file and absent from the other,
// unless CheckPolicy allows it (then it is reported, not counted).
#pragma once

#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace cranebench {

// The default tolerance of a baseline that names none, and the one `check --update` writes into a
// new baseline: |a − b| ≤ 1e-9 + 1e-3·|b|.
inline constexpr double kDefaultAbsTolerance = 1e-9;
inline constexpr double kDefaultRelTolerance = 1e-3;
// {"default": {"abs": 1e-9, "rel": 1e-3}, "rules": []}
nlohmann::json DefaultTolerances();

struct MetricDiff {
  std::string run;     // "scenario/controller"
  std::string metric;  // or "status" / "presence"
  std::string baseline, candidate;
  double allowed = 0.0;
  bool regression = false;
};

struct CheckReport {
  std::vector<MetricDiff> diffs;  // every regression, and the worst passing diff per run
  int runs_checked = 0;
  int metrics_checked = 0;
  int regressions = 0;
};

// What may differ between the two files without being a regression.
struct CheckPolicy {
  bool allow_extra = false;    // candidate runs and metrics the baseline lacks (and an empty one)
  bool allow_missing = false;  // baseline runs and metrics the candidate lacks
};

// Throws InputError (file, pointer, reason) for malformed documents: a run listed twice in either
// file (it would hide the other), a metric that is neither a number nor null, a baseline with no
// runs (unless allow_extra).
CheckReport CheckAgainstBaseline(const nlohmann::json& candidate, const std::string& candidate_file,
                                 const nlohmann::json& baseline, const std::string& baseline_file,
                                 const CheckPolicy& policy = {});

std::string FormatCheckReport(const CheckReport& report);

// The runs of a metrics.json or a baseline by "<scenario>/<controller>/<gains>" (index into
// "runs"), read by the rules of both `check` and `check --update`: "runs" an array, each run with
// string scenario, controller, gains and status and a metrics object of numbers and nulls, no run
// twice. Throws InputError (file, pointer, reason).
std::map<std::string, std::size_t> ReadRuns(const nlohmann::json& doc, const std::string& file);

// `check --update`: a baseline document (pretty JSON text) from a metrics.json read by ReadRuns
// (and holding runs), with the tolerances of `previous` (an earlier baseline, checked as `check`
// checks them; null: none) or the defaults, `description` or the previous one's or a generic one,
// `command` or the previous one's. Throws InputError naming the file at fault.
std::string MakeBaseline(const nlohmann::json& metrics, const std::string& metrics_file,
                         const nlohmann::json& previous, const std::string& previous_file,
                         const std::optional<std::string>& description, const std::string& command);

}  // namespace cranebench
