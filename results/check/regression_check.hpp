// `cranebench check`: compares a metrics.json against a committed baseline with per-metric
// tolerances, for CI gating (issue: CI regression gate).
//
// Baseline file (results/baseline.json):
//   { "description": "...", "command": "how it was made",
//     "tolerances": { "default": {"abs": 1e-9, "rel": 0.01},
//                     "rules": [ {"match": "chattering_", "abs": 0, "rel": 0.5}, ... ] },
//     "runs": [ {"scenario", "controller", "gains", "status", "metrics": {name: number|null}} ] }
// A rule applies when `match` is a substring of "<scenario>/<controller>/<gains>:<metric>" (first
// matching rule wins, else the default), so a rule can name a metric, a controller or both. A
// metric passes when both values are null, or both are numbers with |a − b| ≤ abs + rel·|b|.
// null vs number is a regression either way ("never" appearing or disappearing). A run missing
// from the candidate, or a different status, is a regression; extra candidate runs are reported
// and ignored.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace cranebench {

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

// Throws InputError (file, pointer, reason) for malformed documents.
CheckReport CheckAgainstBaseline(const nlohmann::json& candidate, const std::string& candidate_file,
                                 const nlohmann::json& baseline, const std::string& baseline_file);

std::string FormatCheckReport(const CheckReport& report);

// A baseline document (pretty JSON text) from a metrics.json: runs with their metrics, the given
// tolerances.
std::string MakeBaseline(const nlohmann::json& metrics, const nlohmann::json& tolerances,
                         const std::string& description, const std::string& command);

}  // namespace cranebench
