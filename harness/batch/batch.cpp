#include "harness/batch/batch.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <set>

#include "core/clock.hpp"
#include "core/error.hpp"
#include "core/parallel.hpp"

namespace cranebench {
namespace {

// What a batch runs: the gain set and plant of each scenario, and one run per (scenario, law).
struct BatchPlan {
  std::vector<GainSet> gain_sets;
  std::vector<std::unique_ptr<Plant>> plants;
  std::vector<RunSpec> runs;
};

// Every gain set loads and every scenario name and controller is unique before any work (two runs
// would need the same /runs/<scenario>/<controller> group).
BatchPlan PlanBatch(const std::vector<Scenario>& scenarios, const BatchSettings& settings) {
  std::set<std::string> names;
  for (const Scenario& sc : scenarios) {
    if (!names.insert(sc.name).second) {
      throw InputError(sc.file, "", "scenario name '" + sc.name + "' given twice in one run");
    }
  }
  BatchPlan plan;
  plan.gain_sets.reserve(scenarios.size());
  for (const Scenario& sc : scenarios) {
    plan.gain_sets.push_back(LoadGainSet(sc, settings.gains));
    plan.plants.push_back(std::make_unique<Plant>(sc.plant, sc.ship, sc.disturbances));
  }
  for (std::size_t i = 0; i < scenarios.size(); ++i) {
    const bool own = settings.controllers.empty();
    std::set<ControlLaw> seen;
    for (ControlLaw law : own ? scenarios[i].controllers : settings.controllers) {
      if (!seen.insert(law).second) {
        throw InputError(own ? scenarios[i].file : "--controllers", own ? "/controllers" : "",
                         RepeatedControllerReason(ControlLawName(law)));
      }
      CheckLawStarts(scenarios[i], plan.gain_sets[i], law);
      plan.runs.push_back({&scenarios[i], &plan.gain_sets[i], plan.plants[i].get(), law});
    }
  }
  return plan;
}

}  // namespace

bool BatchResult::all_ok() const {
  for (const RunSummary& r : runs) {
    if (r.outcome.status != RunStatus::kOk) return false;
  }
  return true;
}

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

std::size_t SimulateRuns(const std::vector<RunSpec>& runs, unsigned jobs,
                         const RunnerSettings& runner,
                         const std::function<void(std::size_t, FinishedRun&)>& on_finished) {
  OrderedRunOptions schedule;
  schedule.max_in_flight = InFlightWindow(jobs, runs.size());
  // Within the in-flight window, the run with the most samples first.
  for (const RunSpec& r : runs)
    schedule.cost.push_back(static_cast<double>(RunSamples(*r.scenario)));
  schedule.stop = [&] { return runner.cancel != nullptr && runner.cancel->load(); };
  std::vector<FinishedRun> finished(runs.size());
  std::size_t done = 0;
  bool cancelled = false;
  RunOrdered(
      runs.size(), jobs, [&](std::size_t i) { finished[i] = SimulateRun(runs[i], runner); },
      [&](std::size_t i) {
        // In task order, one at a time. A cancelled run and everything after it is not handed
        // over, so the caller sees a prefix of complete runs (RunOrdered itself completes a
        // prefix: a run finished after an unfinished one is dropped).
        FinishedRun& f = finished[i];
        cancelled = cancelled || f.summary.outcome.status == RunStatus::kCancelled;
        if (!cancelled) {
          on_finished(i, f);
          ++done;
        }
        f = FinishedRun{};
      },
      schedule);
  return done;
}

BatchResult RunBatch(const std::vector<Scenario>& scenarios, const BatchSettings& settings,
                     const std::function<void(const BatchProgress&)>& progress) {
  const BatchPlan plan = PlanBatch(scenarios, settings);
  const std::vector<RunSpec>& runs = plan.runs;
  RunnerSettings runner;
  runner.trace_every = settings.write_traces_file ? settings.trace_every : 0;
  runner.cancel = settings.cancel;
  runner.sample_hook = settings.sample_hook_for_tests;
  runner.isolate = settings.isolate;
  runner.in_process = settings.in_process;
  runner.run_timeout_s = settings.run_timeout_s;
  // Memory of the runs in flight at once (see batch.hpp), checked before anything is written.
  std::vector<TaskMemory> memory;
  for (const RunSpec& r : runs) memory.push_back(RunMemory(*r.scenario, r.law, runner.trace_every));
  CheckInFlightMemory(std::move(memory), InFlightWindow(settings.jobs, runs.size()),
                      runner.trace_every, settings.memory_limit_bytes);
  // Opened before any run, so an unwritable directory fails at once, not after the batch.
  RunOutputWriter writer(settings.out_dir, settings.write_traces_file);

  BatchResult result;
  result.traces_file = writer.traces_file();
  result.metrics_json = writer.metrics_json();
  result.metrics_csv = writer.metrics_csv();
  const auto start = std::chrono::steady_clock::now();
  std::vector<RunSummary> summaries;
  const std::size_t done =
      SimulateRuns(runs, settings.jobs, runner, [&](std::size_t i, FinishedRun& f) {
        const auto write_start = std::chrono::steady_clock::now();
        const double write_cpu_start = ThreadCpuSeconds();
        writer.Write(*runs[i].scenario, *runs[i].gains, runs[i].law, f.summary, f.trace);
        result.output.encode_cpu_s += f.trace.cpu_s;
        f.trace = EncodedRun{};
        result.output.write_cpu_s += ThreadCpuSeconds() - write_cpu_start;
        result.output.write_s += SecondsSince(write_start);
        summaries.push_back(std::move(f.summary));
        if (progress) progress({summaries.size(), runs.size(), SecondsSince(start)});
      });

  // The finished runs are a prefix of the task list, so an interrupted batch keeps exactly runs
  // 0..done−1.
  result.interrupted = done < runs.size();
  result.runs = std::move(summaries);
  // Interrupted before any run finished: nothing to commit, the earlier outputs stay as they were
  // (the writer's temporaries go with it).
  if (result.interrupted && result.runs.empty()) return result;
  result.committed = true;
  const auto commit_start = std::chrono::steady_clock::now();
  writer.Commit(result.runs);
  if (writer.writes_traces()) {
    std::error_code ec;
    result.output.trace_file_bytes = std::filesystem::file_size(result.traces_file, ec);
    if (ec) result.output.trace_file_bytes = 0;
  }
  result.output.commit_s = SecondsSince(commit_start);
  result.output.batch_s = SecondsSince(start);
  return result;
}

}  // namespace cranebench
