#include "scenarios/src/batch.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <exception>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>

#include "core/error.hpp"
#include "core/format.hpp"
#include "core/parallel.hpp"
#include "scenarios/src/atomic_file.hpp"
#include "scenarios/src/h5_writer.hpp"
#include "scenarios/src/run_trace.hpp"

namespace cranebench {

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

bool BatchResult::all_ok() const {
  for (const RunSummary& r : runs) {
    if (r.outcome.status != RunStatus::kOk) return false;
  }
  return true;
}

namespace {

struct Task {
  const Scenario* scenario;
  const GainSet* gains;
  const Plant* plant;
  ControlLaw law;
};

struct TaskResult {
  RunSummary summary;
  // The run's traces, encoded for the file by the worker that simulated it (TraceDatasets()
  // order); empty when no trace file is written or the run was cancelled.
  std::vector<EncodedDataset> traces;
  std::string encode_error;  // why encoding failed (then the writer reports an OutputError)
  double encode_cpu_s = 0.0;
};

// CPU time of the calling thread: what encoding costs, whatever else the machine runs.
double ThreadCpuSeconds() {
  timespec ts{};
  if (::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts) != 0) return 0.0;
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Encodes the recorder's traces and frees them dataset by dataset (a run in flight holds at most
// its raw trace plus what is already encoded, within EstimatedRunBytes), after releasing the
// full-rate metric channels, which are no longer needed once the metrics are computed.
void EncodeTraces(std::unique_ptr<RunRecorder> recorder, TaskResult& r) {
  const double start = ThreadCpuSeconds();
  std::vector<TraceDataset> trace = recorder->TakeTrace();
  recorder.reset();
  r.traces.reserve(trace.size());
  for (TraceDataset& d : trace) {
    const std::size_t rows = d.rows();
    if (d.spec->name == "t") {
      r.traces.push_back(EncodedDataset::Vector(d.data.data(), rows));
    } else {
      r.traces.push_back(EncodedDataset::Matrix(d.data.data(), rows, d.spec->columns.size()));
    }
    d.data = std::vector<double>();
  }
  r.encode_cpu_s = ThreadCpuSeconds() - start;
}

bool IsAdaptive(ControlLaw law) {
  return law == ControlLaw::kZhuKhayatiAsmc || law == ControlLaw::kProposedAsmc;
}

struct SampleCount {
  long samples = 0;
  double last_time_s = 0.0;
};

// Forwards each sample to the recorder and counts them, so that an exception escaping the run is
// reported with the time of the sample it happened in and the number of samples kept.
class IsolatingSink : public SampleSink {
 public:
  IsolatingSink(RunRecorder* recorder, SampleCount* count, const BatchSettings& settings,
                const Task& task)
      : recorder_(recorder), count_(count), settings_(settings), task_(task) {}
  void OnSample(const SampleRecord& record) override {
    count_->last_time_s = record.t;  // a failure in this sample happened at its time
    if (settings_.sample_hook_for_tests) {
      settings_.sample_hook_for_tests(task_.scenario->name, task_.law, record.t);
    }
    recorder_->OnSample(record);
    ++count_->samples;
  }

 private:
  RunRecorder* recorder_;
  SampleCount* count_;
  const BatchSettings& settings_;
  const Task& task_;
};

std::string GiB(std::size_t bytes) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f GiB", static_cast<double>(bytes) / (1024.0 * 1024 * 1024));
  return buf;
}

long RunSamples(const Scenario& sc) {
  return std::lround(sc.simulation.duration_s / sc.sample_period_s) + 1;
}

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

void WriteRun(H5File& file, const Task& task, const TaskResult& result) {
  // HDF5's automatic error printing is a per-thread setting in Debian's build, and this runs on
  // RunOrdered's completion thread: switch it off here too.
  DisableHdf5ErrorPrinting();
  const std::string group =
      "/runs/" + task.scenario->name + "/" + std::string(ControlLawName(task.law));
  if (!result.encode_error.empty()) {
    throw OutputError("cannot write output file '" + file.final_path().string() +
                      "': encoding the traces of '" + group + "': " + result.encode_error);
  }
  file.CreateGroup(group);
  // No traces at all when the run kept none (trace_every 0, or a failure before any sample).
  const std::vector<TraceDatasetSpec>& specs = TraceDatasets();
  if (!result.traces.empty() && result.traces.size() != specs.size()) {
    throw std::logic_error("WriteRun: " + std::to_string(result.traces.size()) +
                           " encoded traces for " + std::to_string(specs.size()) + " datasets");
  }
  for (std::size_t k = 0; k < result.traces.size(); ++k) {
    const std::vector<std::string> columns(specs[k].columns.begin(), specs[k].columns.end());
    file.WriteEncoded(group, specs[k].name, result.traces[k], specs[k].units, columns);
  }
  const RunOutcome& o = result.summary.outcome;
  file.SetStringAttribute(group, "status", StatusName(o.status));
  file.SetStringAttribute(group, "reason", o.reason);
  file.SetDoubleAttribute(group, "failure_time_s",
                          o.status == RunStatus::kOk ? NAN : o.failure_time_s);
  file.SetStringAttribute(group, "scenario", task.scenario->name);
  file.SetStringAttribute(group, "scenario_file", task.scenario->file);
  file.SetStringAttribute(group, "controller", ControlLawName(task.law));
  file.SetStringAttribute(group, "gains_name", task.gains->name);
  file.SetStringAttribute(group, "scenario_json", task.scenario->resolved.dump(2));
  file.SetStringAttribute(group, "gains_json", task.gains->resolved.dump(2));
  file.SetStringAttribute(group, "solver_stats", SolverJson(o.solver).dump());
  file.SetInt64Attribute(group, "samples", o.samples);
  file.SetDoubleAttribute(group, "wall_time_s", o.wall_time_s);
  file.SetStringAttribute(group, "version", CRANEBENCH_VERSION);
  nlohmann::json metrics = nlohmann::json::object();
  for (const NamedMetric& m : ListMetrics(result.summary.metrics)) {
    metrics[m.name] = OptionalJson(m.value);
  }
  file.SetStringAttribute(group, "metrics_json", metrics.dump());
}

}  // namespace

std::string OutputTimingLine(const BatchResult& result) {
  const BatchOutputTiming& o = result.output;
  const double runs = static_cast<double>(std::max<std::size_t>(result.runs.size(), 1));
  char line[320];
  std::snprintf(line, sizeof line,
                "cranebench: output timing: %zu run(s) in %.3f s; encoding %.1f ms CPU per run "
                "(on the workers), writer %.1f ms per run (%.1f ms CPU), commit %.3f s, traces.h5 "
                "%.1f MB\n",
                result.runs.size(), o.batch_s, 1e3 * o.encode_cpu_s / runs, 1e3 * o.write_s / runs,
                1e3 * o.write_cpu_s / runs, o.commit_s,
                static_cast<double>(o.trace_file_bytes) / 1e6);
  return line;
}

std::size_t EstimatedRunBytes(long samples, int trace_every, bool adaptive) {
  const auto n = static_cast<std::size_t>(std::max(samples, 0L));
  const std::size_t metric_channels = adaptive ? 9 : 7;  // RunRecorder's full-rate vectors
  std::size_t trace_columns = 0;
  for (const TraceDatasetSpec& spec : TraceDatasets()) trace_columns += spec.columns.size();
  const std::size_t rows = trace_every > 0 ? n / static_cast<std::size_t>(trace_every) + 1 : 0;
  return sizeof(double) * (2 * metric_channels * n + trace_columns * rows);
}

BatchResult RunBatch(const std::vector<Scenario>& scenarios, const BatchSettings& settings,
                     const std::function<void(const BatchProgress&)>& progress) {
  // Inputs first: every gain set loads and every scenario name is unique before any work.
  std::set<std::string> names;
  for (const Scenario& sc : scenarios) {
    if (!names.insert(sc.name).second) {
      throw InputError(sc.file, "", "scenario name '" + sc.name + "' given twice in one run");
    }
  }
  std::vector<GainSet> gain_sets;
  gain_sets.reserve(scenarios.size());
  std::vector<std::unique_ptr<Plant>> plants;
  for (const Scenario& sc : scenarios) {
    gain_sets.push_back(LoadGainSet(sc, settings.gains));
    plants.push_back(std::make_unique<Plant>(sc.plant, sc.ship, sc.disturbances));
  }
  std::vector<Task> tasks;
  for (std::size_t i = 0; i < scenarios.size(); ++i) {
    const auto& laws =
        settings.controllers.empty() ? scenarios[i].controllers : settings.controllers;
    std::set<ControlLaw> seen;
    for (ControlLaw law : laws) {
      if (!seen.insert(law).second) {
        // Two runs would need the same /runs/<scenario>/<controller> group.
        throw InputError(settings.controllers.empty() ? scenarios[i].file : "--controllers",
                         settings.controllers.empty() ? "/controllers" : "",
                         "controller '" + std::string(ControlLawName(law)) + "' listed twice");
      }
      tasks.push_back({&scenarios[i], &gain_sets[i], plants[i].get(), law});
    }
  }

  // Memory of the runs in flight at once (see batch.hpp), checked before anything is written.
  const unsigned jobs = static_cast<unsigned>(std::min<std::size_t>(
      settings.jobs == 0 ? DefaultJobs() : settings.jobs, std::max<std::size_t>(tasks.size(), 1)));
  const std::size_t in_flight = std::min<std::size_t>(2 * std::size_t{jobs}, tasks.size());
  const int trace_every = settings.write_traces_file ? settings.trace_every : 0;
  {
    std::vector<std::pair<std::size_t, const Task*>> bytes;
    for (const Task& t : tasks) {
      bytes.emplace_back(EstimatedRunBytes(RunSamples(*t.scenario), trace_every, IsAdaptive(t.law)),
                         &t);
    }
    std::sort(bytes.begin(), bytes.end(),
              [](const auto& a, const auto& b) { return a.first > b.first; });
    std::size_t peak = 0;
    for (std::size_t i = 0; i < in_flight; ++i) peak += bytes[i].first;
    if (peak > settings.memory_limit_bytes) {
      const Scenario& largest = *bytes.front().second->scenario;
      throw InputError(
          largest.file, "/simulation/duration_s",
          "the runs in flight would hold about " + GiB(peak) + " of samples in memory (" +
              std::to_string(in_flight) + " run(s) at once, up to " +
              std::to_string(RunSamples(largest)) + " samples each, " +
              (trace_every > 0 ? "traced every " + std::to_string(trace_every) + " sample(s)"
                               : "no traces") +
              "), above the limit of " + GiB(settings.memory_limit_bytes) +
              ": shorten the run, raise --trace-every (0 = no traces) or lower --jobs");
    }
  }

  BatchResult result;
  std::error_code ec;
  std::filesystem::create_directories(settings.out_dir, ec);
  if (ec) {
    throw OutputError("cannot create output directory '" + settings.out_dir.string() +
                      "': " + ec.message());
  }
  result.traces_file = settings.out_dir / "traces.h5";
  result.metrics_json = settings.out_dir / "metrics.json";
  result.metrics_csv = settings.out_dir / "metrics.csv";
  // Opened before any run, so an unwritable directory fails at once, not after the batch.
  std::optional<H5File> h5;
  if (settings.write_traces_file) h5.emplace(result.traces_file);

  const auto start = std::chrono::steady_clock::now();
  std::vector<TaskResult> results(tasks.size());
  std::size_t done = 0;
  bool cancelled = false;
  OrderedRunOptions schedule;
  // The in-flight window (see batch.hpp): RunOrdered starts task i only while fewer than
  // `in_flight` earlier tasks are unwritten, and within it the run with the most samples first.
  schedule.max_in_flight = in_flight;
  for (const Task& t : tasks) schedule.cost.push_back(static_cast<double>(RunSamples(*t.scenario)));
  schedule.stop = [&] { return settings.cancel != nullptr && settings.cancel->load(); };
  RunOrdered(
      tasks.size(), settings.jobs,
      [&](std::size_t i) {
        const Task& t = tasks[i];
        TaskResult& r = results[i];
        r.summary.scenario = t.scenario->name;
        r.summary.controller = std::string(ControlLawName(t.law));
        r.summary.gains = t.gains->name;
        const bool adaptive = IsAdaptive(t.law);
        std::unique_ptr<RunRecorder> recorder;
        SampleCount count;
        try {
          recorder = std::make_unique<RunRecorder>(trace_every, RunSamples(*t.scenario), adaptive);
          IsolatingSink sink(recorder.get(), &count, settings, t);
          ClosedLoopProblem problem = MakeProblem(*t.scenario, *t.plant, t.law, *t.gains);
          problem.cancel = settings.cancel;
          r.summary.outcome = RunClosedLoop(problem, &sink);
          const double end = r.summary.outcome.status == RunStatus::kOk
                                 ? t.scenario->simulation.duration_s
                                 : r.summary.outcome.failure_time_s;
          r.summary.metrics = recorder->ComputeMetrics(t.scenario->window_starts_s, end);
        } catch (const std::exception& e) {
          // Isolation: an unexpected exception fails this run only, as data, with what was
          // recorded up to it.
          r.summary.outcome = RunOutcome{};
          r.summary.outcome.status = RunStatus::kFailed;
          r.summary.outcome.reason = std::string("internal error: ") + e.what();
          r.summary.outcome.failure_time_s = count.last_time_s;
          r.summary.outcome.samples = count.samples;
          r.summary.metrics = RunMetrics{};
          try {
            if (!recorder) recorder = std::make_unique<RunRecorder>(0, 0, adaptive);
            r.summary.metrics =
                recorder->ComputeMetrics(t.scenario->window_starts_s, count.last_time_s);
          } catch (const std::exception&) {
            recorder = std::make_unique<RunRecorder>(0, 0, adaptive);  // nothing kept
          }
        }
        // A cancelled run is never written (see the completion below): nothing to encode.
        if (!h5 || r.summary.outcome.status == RunStatus::kCancelled) return;
        try {
          // The costly part of the output, here on the worker, in parallel with other runs; the
          // serialized writer only stores the encoded chunks.
          EncodeTraces(std::move(recorder), r);
        } catch (const std::exception& e) {
          r.traces.clear();
          r.encode_error = e.what();
        }
      },
      [&](std::size_t i) {
        // Runs in task order, one at a time: the only place HDF5 is touched. A cancelled run and
        // everything after it is not written, so the outputs hold a prefix of complete runs.
        if (cancelled || results[i].summary.outcome.status == RunStatus::kCancelled) {
          cancelled = true;
          results[i].traces.clear();
          return;
        }
        const auto write_start = std::chrono::steady_clock::now();
        const double write_cpu_start = ThreadCpuSeconds();
        if (h5) WriteRun(*h5, tasks[i], results[i]);
        results[i].traces = std::vector<EncodedDataset>();
        result.output.write_cpu_s += ThreadCpuSeconds() - write_cpu_start;
        result.output.write_s +=
            std::chrono::duration<double>(std::chrono::steady_clock::now() - write_start).count();
        result.output.encode_cpu_s += results[i].encode_cpu_s;
        ++done;
        if (progress) {
          progress(
              {done, tasks.size(),
               std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()});
        }
      },
      schedule);

  // RunOrdered completes a prefix of the task list (a run finished after an unfinished one is
  // dropped), so an interrupted batch keeps exactly runs 0..done−1.
  result.interrupted = done < tasks.size();
  for (std::size_t i = 0; i < done; ++i) result.runs.push_back(std::move(results[i].summary));
  // Commit order: the small text files first, the trace file last. A failure on the way leaves
  // the uncommitted trace file to be discarded, so traces.h5 never appears without the metrics of
  // the same invocation; a failing trace commit removes the metrics files written just before.
  const auto commit_start = std::chrono::steady_clock::now();
  WriteFileAtomically(result.metrics_json, MetricsJson(result.runs));
  WriteFileAtomically(result.metrics_csv, MetricsCsv(result.runs));
  if (h5) {
    try {
      h5->SetStringAttribute("/", "version", CRANEBENCH_VERSION);
      h5->Commit();
    } catch (...) {
      std::filesystem::remove(result.metrics_json, ec);
      std::filesystem::remove(result.metrics_csv, ec);
      throw;
    }
    result.output.trace_file_bytes = std::filesystem::file_size(result.traces_file, ec);
    if (ec) result.output.trace_file_bytes = 0;
  }
  const auto end = std::chrono::steady_clock::now();
  result.output.commit_s = std::chrono::duration<double>(end - commit_start).count();
  result.output.batch_s = std::chrono::duration<double>(end - start).count();
  if (const char* env = std::getenv("CRANEBENCH_OUTPUT_TIMING"); env != nullptr && *env != '\0') {
    std::fputs(OutputTimingLine(result).c_str(), stderr);
  }
  return result;
}

std::string MetricsJson(const std::vector<RunSummary>& runs) {
  using nlohmann::ordered_json;  // keys in the documented order, not sorted
  ordered_json doc;
  doc["cranebench_version"] = CRANEBENCH_VERSION;
  doc["runs"] = ordered_json::array();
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
    for (const NamedMetric& m : ListMetrics(r.metrics)) {
      if (m.value && std::isfinite(*m.value)) {
        metrics[m.name] = *m.value;
      } else {
        metrics[m.name] = nullptr;
      }
    }
    run["metrics"] = metrics;
    // Wall time is the one field that differs between identical runs; kept apart from the metrics.
    run["timing"] = {{"wall_time_s", r.outcome.wall_time_s}};
    doc["runs"].push_back(run);
  }
  return doc.dump(2) + "\n";
}

namespace {}  // namespace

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
  out << "scenario,controller,gains,status,reason,failure_time_s,steps,rhs_evaluations";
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
  auto cell = [](const std::optional<double>& v, const char* fmt) {
    if (!v || !std::isfinite(*v)) return std::string("never");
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
    std::snprintf(line, sizeof line, "%-18s %-17s %-7s %8s %8s %8s %8s %8s %9s %9s %8s %9.3f\n",
                  r.scenario.c_str(), r.controller.c_str(),
                  std::string(StatusName(r.outcome.status)).c_str(),
                  w0 ? cell(w0->t_red_swing_s[0], "%.2f").c_str() : "-",
                  w0 ? cell(w0->t_red_swing_s[1], "%.2f").c_str() : "-",
                  w0 ? cell(w0->t_red_peak_fraction_s, "%.2f").c_str() : "-",
                  w0 ? cell(w0->peak_swing_rad, "%.3f").c_str() : "-",
                  w1 ? cell(w1->t_red_swing_s[0], "%.2f").c_str() : "-",
                  cell(m.rms_tracking_error_after_5s_m, "%.4f").c_str(), cell(umax, "%.1f").c_str(),
                  cell(chatter, "%.0f").c_str(), r.outcome.wall_time_s);
    out << line;
    if (r.outcome.status != RunStatus::kOk) {
      out << "    failed at t = " << FormatNumber(r.outcome.failure_time_s)
          << " s: " << r.outcome.reason << "\n";
    }
  }
  return out.str();
}

}  // namespace cranebench
