#include "output/sweep_store.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <system_error>
#include <type_traits>
#include <utility>

#include "core/error.hpp"
#include "core/format.hpp"
#include "json/json_reader.hpp"
#include "json/json_text.hpp"
#include "output/atomic_file.hpp"
#include "output/output_commit.hpp"

namespace cranebench {

namespace fs = std::filesystem;
using nlohmann::json;
using nlohmann::ordered_json;

namespace {

// The inverse of ListMetrics (core/metrics.hpp): strict, so a name this build does not write, or
// one it writes that is missing, is an error.
RunMetrics MetricsFromJson(JsonReader m) {
  RunMetrics out;
  const auto read = [&](const std::string& name, auto& member) {
    if constexpr (std::is_same_v<std::decay_t<decltype(member)>, double>) {
      member = m.Number(name);
    } else {
      member = m.NumberOrNull(name);
    }
  };
  for (std::size_t i = 0; m.Has(WindowPrefix(i) + "start_s"); ++i) {
    VisitWindowMetrics(out.windows.emplace_back(), WindowPrefix(i), read);
  }
  VisitRunWideMetrics(out, read);
  return out;
}

// One entry of MetricsJson's "runs", read back.
RunSummary RunSummaryFromJson(JsonReader run) {
  RunSummary s;
  s.scenario = run.String("scenario");
  s.controller = run.String("controller");
  s.gains = run.String("gains");
  const std::string status = run.Enum("status", {"ok", "failed", "cancelled"});
  s.outcome.status = status == "ok"       ? RunStatus::kOk
                     : status == "failed" ? RunStatus::kFailed
                                          : RunStatus::kCancelled;
  s.outcome.reason = run.StringOrNull("reason").value_or("");
  s.outcome.failure_time_s = run.NumberOrNull("failure_time_s").value_or(0.0);
  s.outcome.samples = run.Integer<long>("samples");
  JsonReader solver = run.Object("solver");
  SolverStats& st = s.outcome.solver;
  st.steps = solver.Integer<long>("steps");
  st.rhs_evaluations = solver.Integer<long>("rhs_evaluations");
  st.error_test_failures = solver.Integer<long>("error_test_failures");
  st.nonlinear_iterations = solver.Integer<long>("nonlinear_iterations");
  st.nonlinear_convergence_failures = solver.Integer<long>("nonlinear_convergence_failures");
  st.reinits = solver.Integer<long>("reinits");
  st.recovery_reinits = solver.Integer<long>("recovery_reinits");
  st.model_evaluations = solver.Integer<long>("model_evaluations", 0L);
  st.local_error_max = solver.NumberOrNull("local_error_max").value_or(NAN);
  st.local_error_mean = solver.NumberOrNull("local_error_mean").value_or(NAN);
  s.metrics = MetricsFromJson(run.Object("metrics"));
  s.outcome.wall_time_s = run.Object("timing").Number("wall_time_s");
  return s;
}

std::string ClipForMessage(const std::string& text) {
  return text.size() <= 64 ? text : text.substr(0, 64) + "...";
}

// Splits CSV text into records (a newline inside quotes belongs to the field).
std::vector<std::string> CsvRecords(const std::string& text) {
  std::vector<std::string> records;
  std::string current;
  bool quoted = false;
  for (char c : text) {
    if (c == '"') quoted = !quoted;
    if (c == '\n' && !quoted) {
      records.push_back(std::move(current));
      current.clear();
    } else {
      current += c;
    }
  }
  if (!current.empty()) records.push_back(std::move(current));
  return records;
}

struct MetricStats {
  std::size_t never = 0;
  std::vector<double> values;  // in run order
};

ordered_json StatsJson(const MetricStats& m) {
  ordered_json out;
  out["n"] = m.values.size();
  out["never"] = m.never;
  const auto number = [](double v) {
    return std::isfinite(v) ? ordered_json(v) : ordered_json(nullptr);
  };
  if (m.values.empty()) {
    for (const char* key : {"mean", "std", "min", "p05", "p50", "p95", "max"}) out[key] = nullptr;
    return out;
  }
  double sum = 0.0;
  for (double v : m.values) sum += v;
  const double mean = sum / static_cast<double>(m.values.size());
  out["mean"] = number(mean);
  if (m.values.size() >= 2) {
    double ss = 0.0;
    for (double v : m.values) ss += (v - mean) * (v - mean);
    out["std"] = number(std::sqrt(ss / static_cast<double>(m.values.size() - 1)));
  } else {
    out["std"] = nullptr;
  }
  std::vector<double> sorted = m.values;
  std::sort(sorted.begin(), sorted.end());
  out["min"] = number(sorted.front());
  out["p05"] = number(Percentile(sorted, 0.05));
  out["p50"] = number(Percentile(sorted, 0.50));
  out["p95"] = number(Percentile(sorted, 0.95));
  out["max"] = number(sorted.back());
  return out;
}

constexpr const char* kStatisticsNote =
    "Per group and controller: runs, failed (status not ok) and failure_rate = failed / runs. "
    "Metric statistics over the runs with status ok: n values, never = null values (\"never\" or "
    "not applicable), mean, std (sample, n - 1; null for n < 2), min, p05, p50, p95 (linear "
    "interpolation between order statistics), max.";

ordered_json Aggregate(const json& plan, const Shard& shard, std::size_t expected,
                       const std::vector<const PointRecord*>& records) {
  std::vector<std::string> controllers;
  for (const json& b : plan.at("bases")) {
    for (const json& c : b.at("controllers")) {
      const std::string name = c.get<std::string>();
      if (std::find(controllers.begin(), controllers.end(), name) == controllers.end())
        controllers.push_back(name);
    }
  }
  // Metric names: the union in order of first appearance; each run's values aligned with them
  // (absent: the metric does not exist for that run, e.g. no impact window).
  std::vector<std::string> names;
  std::map<std::string, std::size_t> column;
  std::size_t runs = 0, failed = 0;
  for (const PointRecord* rec : records) {
    for (const RunSummary& r : rec->runs) {
      ++runs;
      if (r.outcome.status != RunStatus::kOk) ++failed;
      for (const NamedMetric& m : ListMetrics(r.metrics)) {
        if (column.emplace(m.name, names.size()).second) names.push_back(m.name);
      }
    }
  }
  struct Cells {
    std::vector<char> present;
    std::vector<std::optional<double>> values;
  };
  std::map<const RunSummary*, Cells> cells;
  for (const PointRecord* rec : records) {
    for (const RunSummary& r : rec->runs) {
      Cells& c = cells[&r];
      c.present.assign(names.size(), 0);
      c.values.assign(names.size(), std::nullopt);
      for (const NamedMetric& m : ListMetrics(r.metrics)) {
        const std::size_t k = column.at(m.name);
        c.present[k] = 1;
        c.values[k] = m.value;
      }
    }
  }

  struct Group {
    ordered_json axis, value;
    std::function<bool(const PointRecord&)> contains;
  };
  std::vector<Group> groups;
  groups.push_back({nullptr, nullptr, [](const PointRecord&) { return true; }});
  const json& bases = plan.at("bases");
  if (bases.size() > 1) {
    for (const json& b : bases) {
      const std::string name = b.at("name").get<std::string>();
      groups.push_back({"base", name, [name](const PointRecord& p) { return p.base == name; }});
    }
  }
  const json& axes = plan.at("axes");
  for (std::size_t a = 0; a < axes.size(); ++a) {
    if (!axes[a].contains("values")) continue;  // random axes: no two points share a value
    for (const json& v : axes[a].at("values")) {
      groups.push_back({axes[a].at("name").get<std::string>(), ordered_json::parse(v.dump()),
                        [a, v](const PointRecord& p) { return p.values.at(a) == v; }});
    }
  }

  ordered_json out;
  out["cranebench_version"] = plan.at("cranebench_version");
  out["description"] = plan.at("description");
  out["shard"] = shard.ToString();
  out["points_expected"] = expected;
  out["points_finished"] = records.size();
  out["complete"] = records.size() == expected;
  out["runs"] = runs;
  out["failed_runs"] = failed;
  out["statistics"] = kStatisticsNote;
  out["controllers"] = controllers;
  out["axes"] = ordered_json::array();
  for (const json& a : axes) {
    ordered_json axis;
    axis["name"] = a.at("name");
    axis["kind"] = a.contains("values") ? "grid" : "random";
    axis["values"] =
        a.contains("values") ? ordered_json::parse(a.at("values").dump()) : ordered_json(nullptr);
    out["axes"].push_back(axis);
  }
  out["groups"] = ordered_json::array();
  for (const Group& g : groups) {
    for (const std::string& controller : controllers) {
      std::size_t n = 0, n_failed = 0;
      std::vector<MetricStats> stats(names.size());
      for (const PointRecord* rec : records) {
        if (!g.contains(*rec)) continue;
        for (const RunSummary& r : rec->runs) {
          if (r.controller != controller) continue;
          ++n;
          if (r.outcome.status != RunStatus::kOk) {
            ++n_failed;
            continue;
          }
          const Cells& c = cells.at(&r);
          for (std::size_t k = 0; k < names.size(); ++k) {
            if (!c.present[k]) continue;
            if (c.values[k] && std::isfinite(*c.values[k])) {
              stats[k].values.push_back(*c.values[k]);
            } else {
              ++stats[k].never;
            }
          }
        }
      }
      ordered_json group;
      group["controller"] = controller;
      group["axis"] = g.axis;
      group["value"] = g.value;
      group["runs"] = n;
      group["failed"] = n_failed;
      group["failure_rate"] =
          n == 0 ? ordered_json(nullptr)
                 : ordered_json(static_cast<double>(n_failed) / static_cast<double>(n));
      ordered_json metrics = ordered_json::object();
      for (std::size_t k = 0; k < names.size(); ++k) {
        AppendNewMember(metrics, names[k], StatsJson(stats[k]));
      }
      group["metrics"] = metrics;
      out["groups"].push_back(group);
    }
  }
  return out;
}

std::string FormatValue(const json& v) {
  if (v.is_null()) return "all";
  if (v.is_number()) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.4g", v.get<double>());
    return buffer;
  }
  if (v.is_array()) {
    std::string out = "[";
    for (std::size_t i = 0; i < v.size(); ++i) out += (i ? "," : "") + FormatValue(v[i]);
    return out + "]";
  }
  if (v.is_string()) return v.get<std::string>();
  return v.dump();
}

std::string Cell(const json& metrics, const std::string& name, const char* stat, const char* fmt) {
  if (!metrics.contains(name)) return "-";
  const json& stats = metrics.at(name);
  const json& v = stats.at(stat);
  if (v.is_null()) {
    const bool only_never =
        stats.at("n").get<std::size_t>() == 0 && stats.at("never").get<std::size_t>() > 0;
    return only_never ? "never" : "-";
  }
  char buffer[32];
  if (std::abs(v.get<double>()) >= 1e5) fmt = "%.3g";
  std::snprintf(buffer, sizeof buffer, fmt, v.get<double>());
  return buffer;
}

}  // namespace

// The runs of a record as MetricsJson writes them, without the wall times.
json RunsWithoutTiming(const PointRecord& rec) {
  json runs = json::parse(MetricsJson(rec.runs)).at("runs");
  for (json& run : runs) run.erase("timing");
  return runs;
}

PointRecord ParsePointRecord(const std::string& text, const std::string& file,
                             const PlannedPoint& expected) {
  PointRecord rec;
  const json doc = ParseJson(text, file);
  JsonReader r(doc, file);
  rec.index = r.Integer<std::size_t>("point");
  rec.name = r.String("name");
  rec.base = r.String("base");
  rec.values = r.Raw("values");
  (void)r.Strings("overrides");
  const auto mismatch = [&](const std::string& key, const std::string& got,
                            const std::string& want) {
    r.Fail(key, "this file belongs to another sweep: " + key + " is " + got + ", the plan says " +
                    want + " (delete it, or use another output directory)");
  };
  if (rec.index != expected.index) {
    mismatch("point", std::to_string(rec.index), std::to_string(expected.index));
  }
  if (rec.name != expected.name) mismatch("name", rec.name, expected.name);
  if (rec.base != expected.base) mismatch("base", rec.base, expected.base);
  if (rec.values != expected.values) mismatch("values", rec.values.dump(), expected.values.dump());
  const std::vector<JsonReader> runs = r.Objects("runs");
  if (runs.size() != expected.controllers.size()) {
    r.Fail("runs", "expected " + std::to_string(expected.controllers.size()) +
                       " runs (one per controller), got " + std::to_string(runs.size()));
  }
  for (std::size_t i = 0; i < runs.size(); ++i) {
    rec.runs.push_back(RunSummaryFromJson(runs[i]));
    if (rec.runs.back().controller != expected.controllers[i]) {
      r.Fail("runs", "run " + std::to_string(i) + " is controller '" + rec.runs.back().controller +
                         "', the plan says '" + expected.controllers[i] + "'");
    }
  }
  r.Finish();
  return rec;
}

std::vector<PlannedPoint> PlannedPoints(const json& plan) {
  std::map<std::string, std::vector<std::string>> controllers;
  for (const json& b : plan.at("bases")) {
    controllers[b.at("name").get<std::string>()] =
        b.at("controllers").get<std::vector<std::string>>();
  }
  std::vector<PlannedPoint> out;
  const json& points = plan.at("points");
  for (std::size_t i = 0; i < points.size(); ++i) {
    const json& p = points[i];
    const std::string where = "/points/" + std::to_string(i);
    PlannedPoint pp;
    pp.index = p.at("point").get<std::size_t>();
    pp.name = p.at("name").get<std::string>();
    pp.base = p.at("base").get<std::string>();
    pp.values = p.at("values");
    if (pp.index != i) {
      throw PlanError{where + "/point",
                      "expected " + std::to_string(i) + ", got " + std::to_string(pp.index)};
    }
    const std::string expected = PointName(i, points.size());
    if (pp.name != expected) {
      throw PlanError{where + "/name",
                      "expected '" + expected + "', got '" + ClipForMessage(pp.name) + "'"};
    }
    const auto base = controllers.find(pp.base);
    if (base == controllers.end()) {
      throw PlanError{where + "/base",
                      "'" + ClipForMessage(pp.base) + "' is not a base of the plan"};
    }
    pp.controllers = base->second;
    out.push_back(std::move(pp));
  }
  return out;
}

ordered_json MakePlan(const SweepDefinition& s, const std::vector<SweepPoint>& points,
                      int trace_every) {
  ordered_json plan;
  plan["cranebench_sweep_format"] = 1;
  plan["cranebench_version"] = CRANEBENCH_VERSION;
  plan["description"] = s.description;
  plan["mode"] = s.mode == SweepMode::kZip ? "zip" : "grid";
  plan["seed"] = s.seed;
  plan["trace_every"] = trace_every;
  plan["set"] = s.set;
  plan["gains"] = s.gains_ref.empty() ? ordered_json(nullptr) : ordered_json(s.gains_ref);
  plan["bases"] = ordered_json::array();
  for (const SweepBase& b : s.bases) {
    ordered_json base;
    base["ref"] = b.ref;
    base["name"] = b.name;
    base["controllers"] = ordered_json::array();
    for (ControlLaw law : b.controllers) base["controllers"].push_back(ControlLawName(law));
    base["scenario_hash"] = b.scenario_hash;
    base["gains_hash"] = b.gains_hash;
    plan["bases"].push_back(base);
  }
  plan["axes"] = ordered_json::array();
  for (const SweepAxis& a : s.axes) {
    ordered_json axis;
    axis["name"] = a.name;
    axis["pointers"] = a.pointers;
    axis["operation"] = a.operation == AxisOperation::kScale ? "scale" : "set";
    if (a.is_random()) {
      const RandomAxis& r = *a.random;
      ordered_json random;
      random["distribution"] = r.distribution == Distribution::kNormal    ? "normal"
                               : r.distribution == Distribution::kUniform ? "uniform"
                                                                          : "log-uniform";
      if (r.distribution == Distribution::kNormal) {
        random["mean"] = r.mean;
        random["std"] = r.std_dev;
      } else {
        random["low"] = r.low;
        random["high"] = r.high;
      }
      random["samples"] = r.samples;
      axis["random"] = random;
    } else {
      axis["values"] = ordered_json::parse(json(a.values).dump());
    }
    plan["axes"].push_back(axis);
  }
  plan["points"] = ordered_json::array();
  for (const SweepPoint& p : points) {
    ordered_json point;
    point["point"] = p.index;
    point["name"] = p.name;
    point["base"] = s.bases[p.base].name;
    point["values"] = ordered_json::parse(json(p.values).dump());
    plan["points"].push_back(point);
  }
  return plan;
}

// Where two plans first differ, as a pointer ("/points/3").
std::string FirstDifference(const json& a, const json& b, const std::string& pointer) {
  if (a.type() != b.type() || !(a.is_object() || a.is_array()))
    return pointer.empty() ? "/" : pointer;
  if (a.is_object()) {
    for (const auto& [key, value] : a.items()) {
      if (!b.contains(key)) return AppendPointer(pointer, key);
      if (value != b.at(key)) return FirstDifference(value, b.at(key), AppendPointer(pointer, key));
    }
    for (const auto& [key, value] : b.items()) {
      if (!a.contains(key)) return AppendPointer(pointer, key);
    }
  } else {
    for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
      if (a[i] != b[i]) return FirstDifference(a[i], b[i], AppendPointer(pointer, i));
    }
    return AppendPointer(pointer, std::min(a.size(), b.size()));
  }
  return pointer.empty() ? "/" : pointer;
}

bool PlanNeedsWriting(const fs::path& out, const std::string& plan_text, const std::string& what) {
  const fs::path file = out / "sweep.json";
  std::error_code ec;
  if (!fs::exists(file, ec)) return true;
  const std::string text = ReadUserFile(file, kMaxJsonFileBytes);
  if (text == plan_text) return false;
  const json existing = ParseJson(text, file.string());
  const json wanted = json::parse(plan_text);
  if (existing != wanted) {
    throw InputError(file.string(), FirstDifference(existing, wanted),
                     "the output directory holds a different sweep than " + what +
                         " (it differs here): use another --out, or delete it to start over");
  }
  return true;
}

void WriteOrCheckPlan(const fs::path& out, const std::string& plan_text, const std::string& what) {
  if (PlanNeedsWriting(out, plan_text, what)) WriteFileAtomically(out / "sweep.json", plan_text);
}

SweepOutputs WriteOutputs(const fs::path& out, const json& plan, const Shard& shard,
                          std::size_t expected, const std::vector<const PointRecord*>& records,
                          OutputCommit commit) {
  SweepOutputs o;
  o.metrics_json = out / "metrics.json";
  o.metrics_csv = out / "metrics.csv";
  o.aggregate_json = out / "aggregate.json";
  o.points_expected = expected;
  o.points_finished = records.size();

  std::vector<RunSummary> runs;
  std::vector<const PointRecord*> run_point;
  for (const PointRecord* rec : records) {
    for (const RunSummary& r : rec->runs) {
      runs.push_back(r);
      run_point.push_back(rec);
      ++o.runs;
      if (r.outcome.status != RunStatus::kOk) ++o.failed_runs;
    }
  }
  std::vector<std::string> axis_names;
  for (const json& a : plan.at("axes")) axis_names.push_back(a.at("name").get<std::string>());

  // metrics.json: `run`'s document, each run with its point, and the sweep's state. Built run by
  // run as text: the same bytes as dumping the whole document with indent 2, without holding a
  // JSON tree of every run beside it. The outputs (this text, the CSV, the run summaries) still
  // grow with the number of runs, about 2 KiB of JSON and 0.4 KiB of CSV per run
  // (payload-rope.json): the memory bound of a sweep is that, not the runs' samples, which only the
  // points in flight hold (at most --jobs of them).
  ordered_json head;
  head["cranebench_version"] = CRANEBENCH_VERSION;
  head["sweep"] = {{"description", plan.at("description")},
                   {"shard", shard.ToString()},
                   {"points_expected", expected},
                   {"points_finished", records.size()},
                   {"complete", records.size() == expected}};
  head["runs"] = ordered_json::array();
  std::string text = head.dump(2);  // ends with "\"runs\": []\n}"
  if (!runs.empty()) {
    text.resize(text.size() - 3);  // "]\n}"
    text += "\n";
    bool first = true;
    for (const PointRecord* p : records) {
      for (ordered_json run : MetricsJsonRuns(p->runs)) {
        run["point"] = p->index;
        run["point_name"] = p->name;
        run["base"] = p->base;
        ordered_json values = ordered_json::object();
        for (std::size_t a = 0; a < axis_names.size(); ++a) {
          values[axis_names[a]] = ordered_json::parse(p->values.at(a).dump());
        }
        run["axis_values"] = values;
        // An element of "runs" sits at depth 2: its standalone dump, every line indented by 4.
        std::string entry = run.dump(2);
        std::string indented = "    ";
        for (char c : entry) {
          indented += c;
          if (c == '\n') indented += "    ";
        }
        text += (first ? "" : ",\n") + indented;
        first = false;
      }
    }
    text += "\n  ]\n}";
  }
  const std::string metrics_json_text = text + "\n";

  // metrics.csv: `run`'s columns, then the point's.
  const std::vector<std::string> rows = CsvRecords(MetricsCsv(runs));
  std::string csv = rows.at(0);
  for (const std::string_view column : kMetricsCsvPointColumns) (csv += ",") += column;
  for (const std::string& name : axis_names) csv += "," + CsvField(name);
  csv += "\n";
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const PointRecord& p = *run_point[i];
    csv += rows.at(i + 1) + "," + std::to_string(p.index) + "," + p.name + "," + CsvField(p.base);
    for (std::size_t a = 0; a < axis_names.size(); ++a) {
      const json& v = p.values.at(a);
      csv += "," + CsvField(v.is_number() ? FormatNumber(v.get<double>()) : v.dump());
    }
    csv += "\n";
  }
  const ordered_json aggregate = Aggregate(plan, shard, expected, records);
  // The three files, with what `commit` already holds, together or not at all
  // (output_commit.hpp).
  TemporaryOutputFile json_file(o.metrics_json), csv_file(o.metrics_csv),
      aggregate_file(o.aggregate_json);
  json_file.Write(metrics_json_text);
  csv_file.Write(csv);
  aggregate_file.Write(aggregate.dump(2) + "\n");
  for (TemporaryOutputFile* f : {&json_file, &csv_file, &aggregate_file}) {
    f->Finish();
    commit.Replace(*f);
  }
  commit.Run();
  o.table = AggregateTable(json::parse(aggregate.dump()));
  return o;
}

fs::path PointFile(const fs::path& out, const std::string& name) {
  return out / "points" / (name + ".json");
}

double Percentile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) throw std::invalid_argument("Percentile of no values");
  const double h = q * static_cast<double>(sorted.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

std::string AggregateTable(const json& aggregate) {
  // Window 0 from t = 0; window 1 (when the scenario has an impact) from the impact.
  bool impact = false;
  for (const json& g : aggregate.at("groups"))
    impact = impact || g.at("metrics").contains("w1.peak_swing_rad");
  std::ostringstream out;
  char line[512];
  std::snprintf(
      line, sizeof line, "sweep: %s\n  %zu/%zu points%s, %zu runs, %zu failed (shard %s)\n",
      aggregate.at("description").get<std::string>().c_str(),
      aggregate.at("points_finished").get<std::size_t>(),
      aggregate.at("points_expected").get<std::size_t>(),
      aggregate.at("complete").get<bool>() ? "" : " (INCOMPLETE)",
      aggregate.at("runs").get<std::size_t>(), aggregate.at("failed_runs").get<std::size_t>(),
      aggregate.at("shard").get<std::string>().c_str());
  out << line;
  char impact_header[2][64] = {"", ""};
  if (impact) {
    std::snprintf(impact_header[0], sizeof impact_header[0], "  %8s %8s %9s", "imp.peak",
                  "imp.tred", "imp.never");
    std::snprintf(impact_header[1], sizeof impact_header[1], "  %8s %8s %9s", "p50", "p50", "");
  }
  std::snprintf(line, sizeof line, "%-17s %-26s %4s %5s %7s %7s %7s %7s %5s%s %9s %8s\n",
                "controller", "group", "runs", "fail%", "peak", "peak", "tred.05", "tred.05",
                "never", impact_header[0], "rms_e>5s", "max|ux|");
  out << line;
  std::snprintf(line, sizeof line, "%-17s %-26s %4s %5s %7s %7s %7s %7s %5s%s %9s %8s\n", "", "",
                "", "", "p50", "p95", "p50", "p95", "", impact_header[1], "mean[m]", "max[N]");
  out << line;
  for (const json& g : aggregate.at("groups")) {
    const json& m = g.at("metrics");
    const std::string group =
        g.at("axis").is_null() ? "all"
                               : g.at("axis").get<std::string>() + "=" + FormatValue(g.at("value"));
    const json& rate = g.at("failure_rate");
    char fail[16];
    if (rate.is_null()) {
      std::snprintf(fail, sizeof fail, "-");
    } else {
      std::snprintf(fail, sizeof fail, "%.0f", 100.0 * rate.get<double>());
    }
    const auto never = [&](const std::string& name) {
      return m.contains(name) ? std::to_string(m.at(name).at("never").get<std::size_t>())
                              : std::string("-");
    };
    std::string impact_cells;
    if (impact) {
      char buffer[96];
      std::snprintf(buffer, sizeof buffer, "  %8s %8s %9s",
                    Cell(m, "w1.peak_swing_rad", "p50", "%.3f").c_str(),
                    Cell(m, "w1.t_red_0.05rad_s", "p50", "%.2f").c_str(),
                    never("w1.t_red_0.05rad_s").c_str());
      impact_cells = buffer;
    }
    std::snprintf(line, sizeof line, "%-17s %-26s %4s %5s %7s %7s %7s %7s %5s%s %9s %8s\n",
                  g.at("controller").get<std::string>().c_str(), group.substr(0, 26).c_str(),
                  std::to_string(g.at("runs").get<std::size_t>()).c_str(), fail,
                  Cell(m, "w0.peak_swing_rad", "p50", "%.3f").c_str(),
                  Cell(m, "w0.peak_swing_rad", "p95", "%.3f").c_str(),
                  Cell(m, "w0.t_red_0.05rad_s", "p50", "%.2f").c_str(),
                  Cell(m, "w0.t_red_0.05rad_s", "p95", "%.2f").c_str(),
                  never("w0.t_red_0.05rad_s").c_str(), impact_cells.c_str(),
                  Cell(m, "rms_tracking_error_after_5s_m", "mean", "%.4f").c_str(),
                  Cell(m, "max_abs_ux_N", "max", "%.1f").c_str());
    out << line;
  }
  return out.str();
}

std::string PointFileText(const SweepPoint& point, const std::string& base,
                          const std::vector<RunSummary>& runs) {
  ordered_json doc;
  doc["point"] = point.index;
  doc["name"] = point.name;
  doc["base"] = base;
  doc["values"] = ordered_json::parse(json(point.values).dump());
  doc["overrides"] = point.overrides;
  doc["runs"] = MetricsJsonRuns(runs);
  return doc.dump(2) + "\n";
}

}  // namespace cranebench
