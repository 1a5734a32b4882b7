// One closed-loop run as the batch and the sweep run it: isolated (an unexpected exception inside
// the run fails that run only, as data, with the time of the sample it happened in), recorded
// (RunRecorder), measured (its metrics) and, when traces are kept, encoded for the trace file on
// the worker that simulated it, so the writer that stores it in task order only copies chunks.
//
// The worker pool, its in-flight window and the task-order hand-over are core/parallel.hpp's
// RunOrdered; the sink is output/run_outputs.hpp's RunOutputWriter (or a sweep's point
// store).
#pragma once

#include <atomic>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "output/run_outputs.hpp"

namespace cranebench {

// One run: a scenario, the gain set and plant made from it, a law. The pointees must outlive it.
struct RunSpec {
  const Scenario* scenario = nullptr;
  const GainSet* gains = nullptr;
  const Plant* plant = nullptr;
  ControlLaw law = ControlLaw::kPassive;
};

// Where a run is: the time of its latest sample (set before the sample is handed on, so a failure
// inside a sample happened at its time) and the samples recorded. Lock-free atomics, so that they
// may live in memory shared with another process (harness/batch/isolated_run.hpp).
struct RunProgress {
  std::atomic<double> last_time_s{0.0};
  std::atomic<long> samples{0};
};
static_assert(std::atomic<double>::is_always_lock_free && std::atomic<long>::is_always_lock_free);

struct RunnerSettings {
  int trace_every = 10;  // 0: no trace (metrics only)
  // Set from a signal handler: running runs stop within ~1000 samples (status cancelled).
  const std::atomic<bool>* cancel = nullptr;
  // Each run in a worker process of its own (harness/batch/isolated_run.hpp): a run that crashes
  // (a signal), exits or hangs fails alone, as data.
  bool isolate = false;
  // A run of a loaded law (controllers/plugin_law.hpp) is isolated unless this is set
  // (--no-isolate): its code is not the project's, and a crash in it must not end the batch. The
  // laws shipped with cranebench (PluginLaw::shipped) are the project's: in process by default.
  bool in_process = false;
  // > 0: a run still going after this many seconds (wall time) is killed and failed. Implies
  // isolation: a thread stuck inside a law cannot be stopped, a process can.
  double run_timeout_s = 0.0;
  // When set, the run keeps it up to date at every sample (may be null).
  RunProgress* progress = nullptr;
  // Test seam (see BatchSettings::sample_hook_for_tests).
  std::function<void(const std::string& scenario, ControlLaw law, double t)> sample_hook;

  // Whether a run of `law` runs in a worker process: --isolate, a --run-timeout, or a loaded law
  // not shipped with cranebench, without --no-isolate.
  bool Isolates(ControlLaw law) const {
    return isolate || run_timeout_s > 0.0 || (!in_process && LawOf(law).isolated_by_default);
  }
};

struct FinishedRun {
  RunSummary summary;
  EncodedRun trace;  // empty when trace_every is 0 or the run was cancelled
};

// In this process, or in a worker process when settings.Isolates(run.law) (SimulateRunIsolated).
FinishedRun SimulateRun(const RunSpec& run, const RunnerSettings& settings);

// Samples of a run of `scenario` (t = 0 included): the cost known before it runs.
long RunSamples(const Scenario& scenario);

// Bytes one run holds in memory until written: full-rate metric channels (twice: the recorder
// and the copy the metrics are computed from) and the decimated trace.
std::size_t EstimatedRunBytes(long samples, int trace_every, bool adaptive);

// What one task (a run, or a sweep point's runs) holds in memory until written.
struct TaskMemory {
  std::size_t bytes = 0;
  long samples = 0;           // of its longest run
  std::string scenario_file;  // named by the error
};
TaskMemory RunMemory(const Scenario& scenario, ControlLaw law, int trace_every);

// Refuses (InputError naming the largest task's scenario file and /simulation/duration_s) tasks
// whose `in_flight` largest would together need more than `limit_bytes`.
void CheckInFlightMemory(std::vector<TaskMemory> tasks, std::size_t in_flight, int trace_every,
                         std::size_t limit_bytes);

// The in-flight window of a pool of `jobs` workers (jobs 0: DefaultJobs()) over `tasks` tasks:
// 2 × workers, so the peak memory does not grow with the number of tasks.
std::size_t InFlightWindow(unsigned jobs, std::size_t tasks);

}  // namespace cranebench
