#include "harness/check/regression_check.hpp"

#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <sstream>

#include "core/error.hpp"
#include "core/format.hpp"
#include "json/json_text.hpp"

namespace cranebench {
namespace {

struct Tolerance {
  double abs = 0.0, rel = 0.0;
};

struct Rule {
  std::string match;
  Tolerance tol;
};

Tolerance ReadTolerance(const nlohmann::json& j, const std::string& file, const std::string& ptr) {
  if (!j.is_object()) throw InputError(file, ptr, "expected an object {\"abs\": …, \"rel\": …}");
  Tolerance t;
  for (const auto& [key, value] : j.items()) {
    if (key == "match") continue;
    if (key != "abs" && key != "rel") {
      throw InputError(file, ptr + "/" + key, "unknown key '" + key + "' (known: abs, rel)");
    }
    if (!value.is_number() || !std::isfinite(value.get<double>()) || value.get<double>() < 0) {
      throw InputError(file, ptr + "/" + key, "must be a number >= 0");
    }
    (key == "abs" ? t.abs : t.rel) = value.get<double>();
  }
  return t;
}

const nlohmann::json& RequireMember(const nlohmann::json& j, const char* key,
                                    const std::string& file, const std::string& ptr) {
  if (!j.is_object() || !j.contains(key)) {
    throw InputError(file, ptr, std::string("missing required key '") + key + "'");
  }
  return j.at(key);
}

std::string RunKey(const nlohmann::json& run, const std::string& file, const std::string& ptr) {
  std::string key;
  for (const char* k : {"scenario", "controller", "gains"}) {
    const nlohmann::json& v = RequireMember(run, k, file, ptr);
    if (!v.is_string()) throw InputError(file, ptr + "/" + k, "expected a string");
    key += (key.empty() ? "" : "/") + v.get<std::string>();
  }
  return key;
}

std::string Show(const nlohmann::json& v) {
  if (v.is_null()) return "never";
  if (v.is_number()) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.7g", v.get<double>());
    return buf;
  }
  return v.is_string() ? v.get<std::string>() : v.dump();
}

// The tolerances of a baseline (its "tolerances" member; absent: the defaults), checked.
struct Tolerances {
  Tolerance def{kDefaultAbsTolerance, kDefaultRelTolerance};
  std::vector<Rule> rules;
};

Tolerances ReadTolerances(const nlohmann::json& baseline, const std::string& bfile) {
  Tolerances out;
  if (!baseline.is_object() || !baseline.contains("tolerances")) return out;
  const nlohmann::json& t = baseline.at("tolerances");
  if (!t.is_object()) throw InputError(bfile, "/tolerances", "expected an object");
  for (const auto& [key, value] : t.items()) {
    if (key != "default" && key != "rules") {
      throw InputError(bfile, AppendPointer("/tolerances", key),
                       "unknown key '" + key + "' (known: default, rules)");
    }
  }
  if (t.contains("default")) out.def = ReadTolerance(t.at("default"), bfile, "/tolerances/default");
  if (t.contains("rules")) {
    const nlohmann::json& r = t.at("rules");
    if (!r.is_array()) throw InputError(bfile, "/tolerances/rules", "expected an array");
    for (std::size_t i = 0; i < r.size(); ++i) {
      const std::string ptr = "/tolerances/rules/" + std::to_string(i);
      const nlohmann::json& m = RequireMember(r[i], "match", bfile, ptr);
      if (!m.is_string()) throw InputError(bfile, ptr + "/match", "expected a string");
      out.rules.push_back({m.get<std::string>(), ReadTolerance(r[i], bfile, ptr)});
    }
  }
  return out;
}

// An optional string member of a baseline ("description", "command"), checked.
std::optional<std::string> OptionalString(const nlohmann::json& doc, const char* key,
                                          const std::string& file) {
  if (!doc.is_object() || !doc.contains(key)) return std::nullopt;
  const nlohmann::json& v = doc.at(key);
  if (!v.is_string()) {
    throw InputError(file, std::string("/") + key,
                     "expected a string, got " + std::string(v.type_name()));
  }
  return v.get<std::string>();
}

}  // namespace

std::map<std::string, std::size_t> ReadRuns(const nlohmann::json& doc, const std::string& file) {
  const nlohmann::json& runs = RequireMember(doc, "runs", file, "");
  if (!runs.is_array()) throw InputError(file, "/runs", "expected an array");
  std::map<std::string, std::size_t> by_key;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const std::string ptr = "/runs/" + std::to_string(i);
    const std::string key = RunKey(runs[i], file, ptr);
    const auto [it, inserted] = by_key.emplace(key, i);
    if (!inserted) {
      throw InputError(file, ptr,
                       "run '" + key + "' appears twice (also at /runs/" +
                           std::to_string(it->second) + "): one of them would hide the other");
    }
    if (!RequireMember(runs[i], "status", file, ptr).is_string()) {
      throw InputError(file, ptr + "/status", "expected a string");
    }
    const nlohmann::json& metrics = RequireMember(runs[i], "metrics", file, ptr);
    if (!metrics.is_object()) throw InputError(file, ptr + "/metrics", "expected an object");
    for (const auto& [name, value] : metrics.items()) {
      if (!value.is_null() && !value.is_number()) {
        throw InputError(file, AppendPointer(ptr + "/metrics", name),
                         "expected a number or null, got " + std::string(value.type_name()));
      }
    }
  }
  return by_key;
}

namespace {

// The tolerance of metric `name` of run `key`: the first rule matching "key:name", else the
// default.
Tolerance ToleranceFor(const std::string& key, const std::string& name,
                       const Tolerances& tolerances) {
  const std::string qualified = key + ":" + name;
  for (const Rule& r : tolerances.rules) {
    if (qualified.find(r.match) != std::string::npos) return r.tol;
  }
  return tolerances.def;
}

// One run's metrics against the baseline's: every regression is reported, and of the metrics
// within their tolerance the one closest to it (if any moved at all).
void CompareRunMetrics(const std::string& key, const nlohmann::json& bm, const nlohmann::json& cm,
                       const Tolerances& tolerances, const CheckPolicy& policy,
                       CheckReport& report) {
  MetricDiff worst;
  double worst_ratio = -1.0;
  for (const auto& [name, cv] : cm.items()) {
    if (bm.contains(name)) continue;
    report.diffs.push_back({key, name, "absent", Show(cv), 0.0, !policy.allow_extra});
    if (!policy.allow_extra) ++report.regressions;
  }
  for (const auto& [name, bv] : bm.items()) {
    ++report.metrics_checked;
    if (!cm.contains(name)) {
      report.diffs.push_back({key, name, Show(bv), "absent", 0.0, !policy.allow_missing});
      if (!policy.allow_missing) ++report.regressions;
      continue;
    }
    const nlohmann::json& cv = cm.at(name);
    const Tolerance tol = ToleranceFor(key, name, tolerances);
    MetricDiff d{key, name, Show(bv), Show(cv), 0.0, false};
    double ratio = 0.0;
    if (bv.is_null() != cv.is_null()) {
      d.regression = true;
    } else if (!bv.is_null()) {
      const double b = bv.get<double>(), a = cv.get<double>();
      d.allowed = tol.abs + tol.rel * std::abs(b);
      const double diff = std::abs(a - b);
      d.regression = !(diff <= d.allowed);
      ratio = d.allowed > 0 ? diff / d.allowed : (diff > 0 ? INFINITY : 0.0);
    }
    if (d.regression) {
      report.diffs.push_back(d);
      ++report.regressions;
    } else if (ratio > worst_ratio) {
      worst_ratio = ratio;
      worst = d;
    }
  }
  if (worst_ratio > 0.0) report.diffs.push_back(worst);
}

}  // namespace

CheckReport CheckAgainstBaseline(const nlohmann::json& candidate, const std::string& cfile,
                                 const nlohmann::json& baseline, const std::string& bfile,
                                 const CheckPolicy& policy) {
  const Tolerances tolerances = ReadTolerances(baseline, bfile);
  const std::map<std::string, std::size_t> baseline_runs = ReadRuns(baseline, bfile);
  const std::map<std::string, std::size_t> by_key = ReadRuns(candidate, cfile);
  const nlohmann::json& bruns = baseline.at("runs");
  const nlohmann::json& cruns = candidate.at("runs");
  if (bruns.empty() && !policy.allow_extra) {
    throw InputError(bfile, "/runs",
                     "the baseline holds no runs: nothing would be checked (regenerate it with "
                     "--update, or pass --allow-extra)");
  }

  CheckReport report;
  // Candidate runs the baseline does not know: a regression unless allowed (a new run can hide a
  // renamed one).
  for (const auto& [key, i] : by_key) {
    if (baseline_runs.count(key) != 0) continue;
    report.diffs.push_back({key, "presence", "absent", "present", 0.0, !policy.allow_extra});
    if (!policy.allow_extra) ++report.regressions;
  }
  for (std::size_t i = 0; i < bruns.size(); ++i) {
    const std::string ptr = "/runs/" + std::to_string(i);
    const std::string key = RunKey(bruns[i], bfile, ptr);
    ++report.runs_checked;
    auto it = by_key.find(key);
    if (it == by_key.end()) {
      report.diffs.push_back({key, "presence", "present", "missing", 0.0, !policy.allow_missing});
      if (!policy.allow_missing) ++report.regressions;
      continue;
    }
    const std::string cptr = "/runs/" + std::to_string(it->second);
    const nlohmann::json& c = cruns[it->second];
    const nlohmann::json& bstatus = RequireMember(bruns[i], "status", bfile, ptr);
    const nlohmann::json& cstatus = RequireMember(c, "status", cfile, cptr);
    if (bstatus != cstatus) {
      report.diffs.push_back({key, "status", Show(bstatus), Show(cstatus), 0.0, true});
      ++report.regressions;
    }
    const nlohmann::json& bm = RequireMember(bruns[i], "metrics", bfile, ptr);
    const nlohmann::json& cm = RequireMember(c, "metrics", cfile, cptr);
    CompareRunMetrics(key, bm, cm, tolerances, policy, report);
  }
  return report;
}

std::string FormatCheckReport(const CheckReport& r) {
  std::ostringstream out;
  char line[512];
  std::snprintf(line, sizeof line, "%-48s %-30s %14s %14s %12s  %s\n", "run", "metric", "baseline",
                "candidate", "allowed", "verdict");
  out << line;
  for (const MetricDiff& d : r.diffs) {
    std::snprintf(line, sizeof line, "%-48s %-30s %14s %14s %12s  %s\n", d.run.c_str(),
                  d.metric.c_str(), d.baseline.c_str(), d.candidate.c_str(),
                  Show(nlohmann::json(d.allowed)).c_str(),
                  d.regression ? "REGRESSION"
                  : d.baseline == "absent" || d.candidate == "absent" || d.metric == "presence"
                      ? "allowed"
                      : "ok (worst)");
    out << line;
  }
  out << r.runs_checked << " runs, " << r.metrics_checked << " metrics checked: " << r.regressions
      << (r.regressions == 1 ? " regression\n" : " regressions\n");
  return out.str();
}

nlohmann::json DefaultTolerances() {
  return {{"default", {{"abs", kDefaultAbsTolerance}, {"rel", kDefaultRelTolerance}}},
          {"rules", nlohmann::json::array()}};
}

std::string MakeBaseline(const nlohmann::json& metrics, const std::string& metrics_file,
                         const nlohmann::json& previous, const std::string& previous_file,
                         const std::optional<std::string>& description,
                         const std::string& command) {
  // Read as `check` reads them, so the baseline written is one `check` accepts.
  (void)ReadRuns(metrics, metrics_file);
  if (metrics.at("runs").empty()) {
    throw InputError(metrics_file, "/runs", "holds no runs: a baseline of it would check nothing");
  }
  (void)ReadTolerances(previous, previous_file);
  const std::optional<std::string> previous_description =
      OptionalString(previous, "description", previous_file);
  const std::optional<std::string> previous_command =
      OptionalString(previous, "command", previous_file);
  nlohmann::ordered_json out;
  out["description"] =
      description.value_or(previous_description.value_or("cranebench regression baseline"));
  out["command"] = command.empty() ? previous_command.value_or("") : command;
  // The previous baseline's tolerances are kept as written (checked above).
  out["tolerances"] = previous.is_object() && previous.contains("tolerances")
                          ? previous.at("tolerances")
                          : DefaultTolerances();
  out["runs"] = nlohmann::ordered_json::array();
  for (const auto& run : metrics.at("runs")) {
    nlohmann::ordered_json r;
    for (const char* k : {"scenario", "controller", "gains", "status", "metrics"}) r[k] = run.at(k);
    out["runs"].push_back(r);
  }
  return out.dump(2) + "\n";
}

}  // namespace cranebench
