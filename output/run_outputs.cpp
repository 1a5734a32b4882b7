#include "output/run_outputs.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "core/clock.hpp"
#include "core/error.hpp"
#include "core/format.hpp"
#include "json/json_text.hpp"
#include "output/atomic_file.hpp"
#include "output/output_commit.hpp"

namespace cranebench {
namespace {

nlohmann::json OptionalJson(const std::optional<double>& v) {
  if (!v || !std::isfinite(*v)) return nullptr;
  return *v;
}

nlohmann::json SolverJson(const SolverStats& s) {
  return {{"steps", s.steps},
          {"rhs_evaluations", s.rhs_evaluations},
          {"error_test_failures", s.error_test_failures},
          {"nonlinear_iterations", s.nonlinear_iterations},
          {"nonlinear_convergence_failures", s.nonlinear_convergence_failures},
          {"reinits", s.reinits},
          {"recovery_reinits", s.recovery_reinits},
          {"model_evaluations", s.model_evaluations},
          {"local_error_max", OptionalJson(s.local_error_max)},
          {"local_error_mean", OptionalJson(s.local_error_mean)}};
}

}  // namespace

std::string_view StatusName(RunStatus status) {
  switch (status) {
    case RunStatus::kOk:
      return "ok";
    case RunStatus::kFailed:
      return "failed";
    case RunStatus::kCancelled:
      return "cancelled";
  }
  return "unknown";
}

EncodedRun EncodeTrace(std::vector<TraceDataset> trace) {
  EncodedRun r;
  const double start = ThreadCpuSeconds();
  try {
    r.datasets.reserve(trace.size());
    for (TraceDataset& d : trace) {
      const std::size_t rows = d.rows();
      if (d.spec->one_dimensional) {
        r.datasets.push_back(EncodedDataset::Vector(d.data.data(), rows));
      } else {
        r.datasets.push_back(EncodedDataset::Matrix(d.data.data(), rows, d.spec->columns.size()));
      }
      d.data = std::vector<double>();
    }
  } catch (const std::exception& e) {
    r.datasets.clear();
    r.error = e.what();
  }
  r.cpu_s = ThreadCpuSeconds() - start;
  return r;
}

void WriteRunGroup(H5File& file, const Scenario& scenario, const GainSet& gains, ControlLaw law,
                   const RunSummary& summary, const EncodedRun& encoded) {
  const std::string group = "/runs/" + scenario.name + "/" + std::string(ControlLawName(law));
  if (!encoded.error.empty()) {
    throw OutputError("cannot write output file '" + file.final_path().string() +
                      "': encoding the traces of '" + group + "': " + encoded.error);
  }
  file.CreateGroup(group);
  // No traces at all when the run kept none (trace_every 0, or a failure before any sample).
  const std::vector<TraceDatasetSpec>& specs = TraceDatasetsOf(law);
  if (!encoded.datasets.empty() && encoded.datasets.size() != specs.size()) {
    throw std::logic_error("WriteRunGroup: " + std::to_string(encoded.datasets.size()) +
                           " encoded traces for " + std::to_string(specs.size()) + " datasets");
  }
  const std::string law_signals = group + "/law_signals";  // a loaded law's signals
  if (!encoded.datasets.empty() && specs.size() > TraceDatasets().size()) {
    file.CreateGroup(law_signals);
  }
  for (std::size_t k = 0; k < encoded.datasets.size(); ++k) {
    const std::vector<std::string> columns(specs[k].columns.begin(), specs[k].columns.end());
    file.WriteEncoded(specs[k].law_signal ? law_signals : group, specs[k].name, encoded.datasets[k],
                      specs[k].units, columns);
  }
  const RunOutcome& o = summary.outcome;
  file.SetStringAttribute(group, "status", StatusName(o.status));
  file.SetStringAttribute(group, "reason", o.reason);
  file.SetDoubleAttribute(group, "failure_time_s",
                          o.status == RunStatus::kOk ? NAN : o.failure_time_s);
  file.SetStringAttribute(group, "scenario", scenario.name);
  file.SetStringAttribute(group, "scenario_file", scenario.file);
  file.SetStringAttribute(group, "controller", ControlLawName(law));
  file.SetStringAttribute(group, "gains_name", gains.name);
  file.SetStringAttribute(group, "scenario_json", scenario.resolved.dump(2));
  file.SetStringAttribute(group, "gains_json", gains.resolved.dump(2));
  file.SetStringAttribute(group, "solver_stats", SolverJson(o.solver).dump());
  file.SetInt64Attribute(group, "samples", o.samples);
  file.SetDoubleAttribute(group, "wall_time_s", o.wall_time_s);
  file.SetStringAttribute(group, "version", CRANEBENCH_VERSION);
  nlohmann::json metrics = nlohmann::json::object();
  for (const NamedMetric& m : ListMetrics(summary.metrics)) {
    metrics[m.name] = OptionalJson(m.value);
  }
  file.SetStringAttribute(group, "metrics_json", metrics.dump());
}

nlohmann::ordered_json MetricsJsonRuns(const std::vector<RunSummary>& runs) {
  using nlohmann::ordered_json;  // keys in the documented order, not sorted
  ordered_json out = ordered_json::array();
  for (const RunSummary& r : runs) {
    ordered_json run;
    run["scenario"] = r.scenario;
    run["controller"] = r.controller;
    run["gains"] = r.gains;
    run["status"] = StatusName(r.outcome.status);
    run["reason"] =
        r.outcome.reason.empty() ? ordered_json(nullptr) : ordered_json(r.outcome.reason);
    run["failure_time_s"] = r.outcome.status == RunStatus::kOk
                                ? ordered_json(nullptr)
                                : ordered_json(r.outcome.failure_time_s);
    run["samples"] = r.outcome.samples;
    run["solver"] = ordered_json::parse(SolverJson(r.outcome.solver).dump());
    ordered_json metrics = ordered_json::object();
    for (NamedMetric& m : ListMetrics(r.metrics)) {
      AppendNewMember(
          metrics, std::move(m.name),
          m.value && std::isfinite(*m.value) ? ordered_json(*m.value) : ordered_json(nullptr));
    }
    run["metrics"] = std::move(metrics);
    // Wall time is the one field that differs between identical runs; kept apart from the metrics.
    run["timing"] = {{"wall_time_s", r.outcome.wall_time_s}};
    out.push_back(std::move(run));
  }
  return out;
}

std::string MetricsJson(const std::vector<RunSummary>& runs) {
  nlohmann::ordered_json doc;
  doc["cranebench_version"] = CRANEBENCH_VERSION;
  doc["runs"] = MetricsJsonRuns(runs);
  return doc.dump(2) + "\n";
}

std::string MetricsCsv(const std::vector<RunSummary>& runs) {
  // Columns: the union of metric names in order of first appearance (a scenario with an impact
  // has a second window). Empty cell = null ("never" / not applicable).
  std::vector<std::string> names;
  std::set<std::string> seen;
  std::vector<std::map<std::string, std::optional<double>>> values;
  for (const RunSummary& r : runs) {
    std::map<std::string, std::optional<double>> row;
    for (const NamedMetric& m : ListMetrics(r.metrics)) {
      if (seen.insert(m.name).second) names.push_back(m.name);
      row[m.name] = m.value;
    }
    values.push_back(std::move(row));
  }
  std::ostringstream out;
  for (const std::string_view column : kMetricsCsvRunColumns) {
    out << (column == kMetricsCsvRunColumns.front() ? "" : ",") << column;
  }
  for (const std::string& n : names) out << "," << n;
  out << "\n";
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const RunSummary& r = runs[i];
    out << CsvField(r.scenario) << "," << CsvField(r.controller) << "," << CsvField(r.gains) << ","
        << StatusName(r.outcome.status) << "," << CsvField(r.outcome.reason) << ","
        << (r.outcome.status == RunStatus::kOk ? "" : FormatNumber(r.outcome.failure_time_s)) << ","
        << r.outcome.solver.steps << "," << r.outcome.solver.rhs_evaluations;
    for (const std::string& n : names) {
      out << ",";
      auto it = values[i].find(n);
      if (it != values[i].end() && it->second && std::isfinite(*it->second)) {
        out << FormatNumber(*it->second);
      }
    }
    out << "\n";
  }
  return out.str();
}

std::string MetricsTable(const std::vector<RunSummary>& runs) {
  // A null cell says what null means for its metric (core/metrics.hpp): a t_red that never
  // settled; no sample after 5 s (the run, or its part before a failure, is shorter); no sample
  // at all (a window the run never reached, a run failed at its first sample).
  auto cell = [](const std::optional<double>& v, const char* fmt, const char* null_text) {
    if (!v || !std::isfinite(*v)) return std::string(null_text);
    char buf[32];
    if (std::abs(*v) >= 1e6) fmt = "%.3g";  // blown-up forces and gains
    std::snprintf(buf, sizeof buf, fmt, *v);
    return std::string(buf);
  };
  std::ostringstream out;
  char line[512];
  std::snprintf(line, sizeof line, "%-18s %-17s %-7s %8s %8s %8s %8s %8s %9s %9s %8s %9s\n",
                "scenario", "controller", "status", "tred.02", "tred.05", "tred10%", "peak",
                "impact", "rms_e>5s", "max|u|", "chatter", "wall[s]");
  out << line;
  std::snprintf(line, sizeof line, "%-18s %-17s %-7s %8s %8s %8s %8s %8s %9s %9s %8s %9s\n", "", "",
                "", "[s]", "[s]", "[s]", "[rad]", "tred.02", "[m]", "[N]", "[N/s]", "");
  out << line;
  for (const RunSummary& r : runs) {
    const RunMetrics& m = r.metrics;
    const WindowMetrics* w0 = m.windows.empty() ? nullptr : &m.windows[0];
    const WindowMetrics* w1 = m.windows.size() > 1 ? &m.windows[1] : nullptr;
    std::optional<double> umax;
    if (m.max_abs_ux_N && m.max_abs_uy_N) umax = std::max(*m.max_abs_ux_N, *m.max_abs_uy_N);
    std::optional<double> chatter;
    if (m.chattering_ux_N_per_s && m.chattering_uy_N_per_s) {
      chatter = *m.chattering_ux_N_per_s + *m.chattering_uy_N_per_s;
    }
    // A window without samples has no t_red to speak of, "never" would say it did not settle.
    const auto t_red = [&](const WindowMetrics* w, const std::optional<double>& v) {
      return w == nullptr || !w->peak_swing_rad ? std::string("-") : cell(v, "%.2f", "never");
    };
    std::snprintf(
        line, sizeof line, "%-18s %-17s %-7s %8s %8s %8s %8s %8s %9s %9s %8s %9.3f\n",
        r.scenario.c_str(), r.controller.c_str(), std::string(StatusName(r.outcome.status)).c_str(),
        t_red(w0, w0 ? w0->t_red_swing_s[0] : std::nullopt).c_str(),
        t_red(w0, w0 ? w0->t_red_swing_s[1] : std::nullopt).c_str(),
        t_red(w0, w0 ? w0->t_red_peak_fraction_s : std::nullopt).c_str(),
        w0 ? cell(w0->peak_swing_rad, "%.3f", "-").c_str() : "-",
        t_red(w1, w1 ? w1->t_red_swing_s[0] : std::nullopt).c_str(),
        cell(m.rms_tracking_error_after_5s_m, "%.4f", "run<5s").c_str(),
        cell(umax, "%.1f", "-").c_str(), cell(chatter, "%.0f", "-").c_str(), r.outcome.wall_time_s);
    out << line;
    if (r.outcome.status != RunStatus::kOk) {
      out << "    failed at t = " << FormatNumber(r.outcome.failure_time_s)
          << " s: " << r.outcome.reason << "\n";
    }
  }
  return out.str();
}

RunOutputWriter::RunOutputWriter(std::filesystem::path out_dir, bool write_traces, bool lock)
    : out_dir_(std::move(out_dir)) {
  if (lock) {
    lock_.emplace(out_dir_, OutputKind::kRun, FolderLock::Mode::kFailIfHeld);  // creates the folder
  } else {
    CreateOutputDirectory(out_dir_);
  }
  RemoveStaleTemporaries(out_dir_);
  for (const auto& output : {metrics_json(), metrics_csv(), traces_file()}) {
    RequireReplaceable(output);
  }
  json_.emplace(metrics_json());
  csv_.emplace(metrics_csv());
  if (write_traces) h5_.emplace(traces_file());
}

void RunOutputWriter::Write(const Scenario& scenario, const GainSet& gains, ControlLaw law,
                            const RunSummary& summary, const EncodedRun& encoded) {
  if (h5_) WriteRunGroup(*h5_, scenario, gains, law, summary, encoded);
}

void RunOutputWriter::Commit(const std::vector<RunSummary>& runs) {
  json_->Write(MetricsJson(runs));
  json_->Finish();
  csv_->Write(MetricsCsv(runs));
  csv_->Finish();
  OutputCommit commit;
  commit.Replace(*json_);
  commit.Replace(*csv_);
  if (h5_) {
    h5_->SetStringAttribute("/", "version", CRANEBENCH_VERSION);
    h5_->Finish();
    commit.Replace(h5_->temporary());
  } else {
    commit.Remove(traces_file());
  }
  commit.Run();
}

}  // namespace cranebench
