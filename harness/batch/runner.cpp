#include "harness/batch/runner.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <memory>
#include <utility>

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "harness/batch/isolated_run.hpp"

namespace cranebench {
namespace {

struct SampleCount {
  long samples = 0;
  double last_time_s = 0.0;
};

// Forwards each sample to the recorder and counts them, so that an exception escaping the run is
// reported with the time of the sample it happened in and the number of samples kept.
class IsolatingSink : public SampleSink {
 public:
  IsolatingSink(RunRecorder* recorder, SampleCount* count, const RunnerSettings& settings,
                const RunSpec& run)
      : recorder_(recorder), count_(count), settings_(settings), run_(run) {}
  void OnSample(const SampleRecord& record) override {
    count_->last_time_s = record.t;  // a failure in this sample happened at its time
    RunProgress* progress = settings_.progress;
    if (progress) progress->last_time_s.store(record.t, std::memory_order_relaxed);
    if (settings_.sample_hook) settings_.sample_hook(run_.scenario->name, run_.law, record.t);
    recorder_->OnSample(record);
    ++count_->samples;
    if (progress) progress->samples.store(count_->samples, std::memory_order_relaxed);
  }

 private:
  RunRecorder* recorder_;
  SampleCount* count_;
  const RunnerSettings& settings_;
  const RunSpec& run_;
};

std::string GiB(std::size_t bytes) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f GiB", static_cast<double>(bytes) / (1024.0 * 1024 * 1024));
  return buf;
}

}  // namespace

long RunSamples(const Scenario& sc) {
  return std::lround(sc.simulation.duration_s / sc.sample_period_s) + 1;
}

std::size_t EstimatedRunBytes(long samples, int trace_every, bool adaptive) {
  const auto n = static_cast<std::size_t>(std::max(samples, 0L));
  const std::size_t metric_channels = adaptive ? 9 : 7;  // RunRecorder's full-rate vectors
  std::size_t trace_columns = 0;
  for (const TraceDatasetSpec& spec : TraceDatasets()) trace_columns += spec.columns.size();
  const std::size_t rows = trace_every > 0 ? n / static_cast<std::size_t>(trace_every) + 1 : 0;
  return sizeof(double) * (2 * metric_channels * n + trace_columns * rows);
}

std::size_t InFlightWindow(unsigned jobs, std::size_t tasks) {
  const std::size_t workers =
      std::min<std::size_t>(jobs == 0 ? DefaultJobs() : jobs, std::max<std::size_t>(tasks, 1));
  return std::min<std::size_t>(2 * workers, tasks);
}

TaskMemory RunMemory(const Scenario& scenario, ControlLaw law, int trace_every) {
  const long samples = RunSamples(scenario);
  return {EstimatedRunBytes(samples, trace_every, LawOf(law).adaptive), samples, scenario.file};
}

void CheckInFlightMemory(std::vector<TaskMemory> tasks, std::size_t in_flight, int trace_every,
                         std::size_t limit_bytes) {
  std::sort(tasks.begin(), tasks.end(),
            [](const TaskMemory& a, const TaskMemory& b) { return a.bytes > b.bytes; });
  std::size_t peak = 0;
  for (std::size_t i = 0; i < std::min(in_flight, tasks.size()); ++i) peak += tasks[i].bytes;
  if (peak <= limit_bytes) return;
  const TaskMemory& largest = tasks.front();
  throw InputError(
      largest.scenario_file, "/simulation/duration_s",
      "the runs in flight would hold about " + GiB(peak) + " of samples in memory (" +
          std::to_string(in_flight) + " run(s) at once, up to " + std::to_string(largest.samples) +
          " samples each, " +
          (trace_every > 0 ? "traced every " + std::to_string(trace_every) + " sample(s)"
                           : "no traces") +
          "), above the limit of " + GiB(limit_bytes) +
          ": shorten the run, raise --trace-every (0 = no traces) or lower --jobs");
}

FinishedRun SimulateRun(const RunSpec& run, const RunnerSettings& settings) {
  if (settings.Isolates(run.law)) return SimulateRunIsolated(run, settings);
  FinishedRun r;
  r.summary.scenario = run.scenario->name;
  r.summary.controller = std::string(ControlLawName(run.law));
  r.summary.gains = run.gains->name;
  const bool adaptive = LawOf(run.law).adaptive;
  std::unique_ptr<RunRecorder> recorder;
  SampleCount count;
  try {
    recorder = std::make_unique<RunRecorder>(settings.trace_every, RunSamples(*run.scenario),
                                             adaptive, run.law);
    IsolatingSink sink(recorder.get(), &count, settings, run);
    ClosedLoopProblem problem = MakeProblem(*run.scenario, *run.plant, run.law, *run.gains);
    problem.cancel = settings.cancel;
    r.summary.outcome = RunClosedLoop(problem, &sink);
    const double end = r.summary.outcome.status == RunStatus::kOk
                           ? run.scenario->simulation.duration_s
                           : r.summary.outcome.failure_time_s;
    r.summary.metrics = recorder->ComputeMetrics(run.scenario->window_starts_s, end);
  } catch (const std::exception& e) {
    // Isolation: an unexpected exception fails this run only, as data, with what was recorded up
    // to it.
    r.summary.outcome = RunOutcome{};
    r.summary.outcome.status = RunStatus::kFailed;
    r.summary.outcome.reason = std::string("internal error: ") + e.what();
    r.summary.outcome.failure_time_s = count.last_time_s;
    r.summary.outcome.samples = count.samples;
    r.summary.metrics = RunMetrics{};
    try {
      if (!recorder) recorder = std::make_unique<RunRecorder>(0, 0, adaptive);
      r.summary.metrics =
          recorder->ComputeMetrics(run.scenario->window_starts_s, count.last_time_s);
    } catch (const std::exception&) {
      recorder = std::make_unique<RunRecorder>(0, 0, adaptive);  // nothing kept
    }
  }
  // A cancelled run is never written: nothing to encode.
  if (settings.trace_every <= 0 || r.summary.outcome.status == RunStatus::kCancelled) return r;
  // The costly part of the output, here on the worker, in parallel with other runs. The full-rate
  // metric channels go first (no longer needed once the metrics are computed), then the trace
  // dataset by dataset, so a run in flight stays within EstimatedRunBytes.
  std::vector<TraceDataset> trace = recorder->TakeTrace();
  recorder.reset();
  r.trace = EncodeTrace(std::move(trace));
  return r;
}

}  // namespace cranebench
