// `cranebench run`: the (scenario × controller) matrix as independent jobs on a worker pool, each
// run recorded by a RunRecorder, results written in task order (so the files do not depend on
// completion order or on the number of workers): one HDF5 file per invocation, metrics.json and
// metrics.csv, all written under temporary names and renamed when complete.
//
// A failed run (solver error, divergence, non-finite force) is data: status, reason and time in
// every output; the other runs go on. So is a run that throws (an unexpected exception inside the
// run: reason "internal error: ..."); only bad input and output failures end a batch.
//
// Scheduling: runs start by decreasing sample count (the cost known before a run; ties in task
// order) within the in-flight window below; each worker encodes its run's traces for the file
// (EncodedDataset) and RunOrdered's completion thread writes them in task order, so a worker never
// waits for the writer while the window has room.
//
// Memory: a run holds its full-rate metric channels and its decimated trace until it is encoded,
// then the encoded trace until it is written.
// At most 2 × jobs runs are in flight (running, or finished and waiting for their turn to be
// written in task order), so the peak does not grow with the number of runs; a batch whose
// in-flight runs would need more than BatchSettings::memory_limit_bytes is refused before any
// run (InputError naming the scenario file and /simulation/duration_s).
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "core/metrics.hpp"
#include "harness/batch/runner.hpp"
#include "output/run_outputs.hpp"
#include "scenarios/reader/scenario.hpp"

namespace cranebench {

struct BatchSettings {
  std::vector<ControlLaw> controllers;  // empty: each scenario's own list
  std::string gains;                    // empty: each scenario's own gain set
  unsigned jobs = 0;                    // 0: hardware threads
  int trace_every = 10;                 // 0: no traces (metrics only)
  std::filesystem::path out_dir = "out";
  bool write_traces_file = true;
  // Set from a signal handler: no new run starts, running ones stop within ~1000 samples.
  const std::atomic<bool>* cancel = nullptr;
  // Refuse the batch when the estimated memory of its in-flight runs exceeds this.
  std::size_t memory_limit_bytes = std::size_t{8} << 30;
  // Each run in a worker process, and a time limit per run (> 0; implies isolate): see
  // RunnerSettings and harness/batch/isolated_run.hpp.
  bool isolate = false;
  bool in_process = false;  // --no-isolate: loaded laws too run in this process
  double run_timeout_s = 0.0;
  // Test seam (not reachable from the CLI or any input file): called with every sample of every
  // run, inside the run's isolation; an exception it throws stands for an unexpected failure
  // inside a run.
  std::function<void(const std::string& scenario, ControlLaw law, double t)> sample_hook_for_tests;
};

struct BatchProgress {
  std::size_t done = 0, total = 0;
  double elapsed_s = 0.0;
};

// Where a batch's output time goes (wall-clock and CPU figures, so never part of any output file).
// RunBatch returns it and prints nothing; `cranebench run` prints OutputTimingLine to stderr when
// CRANEBENCH_OUTPUT_TIMING is set to a non-empty value (cli/run_command.cpp; scripts/time_matrix.sh
// uses it).
struct BatchOutputTiming {
  double encode_cpu_s = 0.0;  // thread CPU time the workers spent encoding the written runs' traces
  double write_s = 0.0;       // wall time of the serialized HDF5 writes of the written runs
  double write_cpu_s = 0.0;   // their thread CPU time (what they cost, whatever else runs)
  double commit_s = 0.0;      // metrics files, then the trace file's flush, close, fsync, rename
  double batch_s = 0.0;       // from the first run's start to the end of the commit
  std::uintmax_t trace_file_bytes = 0;
};

struct BatchResult {
  std::vector<RunSummary> runs;  // in task order: scenarios as given, controllers as listed
  std::filesystem::path traces_file, metrics_json, metrics_csv;
  bool interrupted = false;  // stopped early: runs holds the finished ones only
  bool committed = false;    // the outputs were written (not when interrupted before any run)
  BatchOutputTiming output;
  bool all_ok() const;
};

// One line: runs, batch time, encoding CPU and writer time per written run, commit time, file size.
std::string OutputTimingLine(const BatchResult& result);

// The simulations of a batch without its outputs (RunBatch writes them; `tune` scores them): `runs`
// on a pool of `jobs` workers (0: hardware threads) by core/parallel.hpp's RunOrdered, the most
// samples first within an in-flight window of 2 × jobs, each finished run handed to `on_finished`
// in task order, one at a time, on one thread. A cancelled run (runner.cancel raised) and every
// run after it are not handed over, so the runs handed over are a prefix of `runs`; returns their
// number. The results do not depend on `jobs`.
std::size_t SimulateRuns(const std::vector<RunSpec>& runs, unsigned jobs,
                         const RunnerSettings& runner,
                         const std::function<void(std::size_t, FinishedRun&)>& on_finished);

// Loads every gain set first (bad input throws InputError before any run), then runs the batch.
// Output failures throw OutputError; nothing is left under the final names.
BatchResult RunBatch(const std::vector<Scenario>& scenarios, const BatchSettings& settings,
                     const std::function<void(const BatchProgress&)>& progress = nullptr);

}  // namespace cranebench
