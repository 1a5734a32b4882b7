// `cranebench sweep` and `cranebench merge`: the points of a sweep file
// (scenarios/reader/sweep_file.hpp) run on the worker pool and stored point by point
// (output/sweep_store.hpp), so that an interrupted sweep resumes, shards split it
// deterministically across processes or machines, and a merge puts them back together bit for bit.
//
// A point is one task of the pool (core/parallel.hpp RunOrdered): a worker loads its scenario and
// simulates its runs one after the other (harness/batch/runner.hpp); the finished points are handed
// over in point order, one at a time, to the store, which writes the point's traces (with
// --trace-every N > 0: traces/pNNNN/, the `run` outputs of the point) and then its point file.
#pragma once

#include <atomic>
#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "output/sweep_store.hpp"
#include "scenarios/reader/sweep_file.hpp"

namespace cranebench {

struct SweepSettings {
  unsigned jobs = 0;    // 0: hardware threads
  int trace_every = 0;  // 0: no traces
  std::filesystem::path out_dir = "sweep-out";
  Shard shard;
  // Set from a signal handler: no new point starts, running ones stop and are discarded.
  const std::atomic<bool>* cancel = nullptr;
  // Refuse the sweep when the estimated memory of its in-flight points exceeds this.
  std::size_t memory_limit_bytes = std::size_t{8} << 30;
  // Each run in a worker process, and a time limit per run (> 0; implies isolate): see
  // RunnerSettings and harness/batch/isolated_run.hpp.
  bool isolate = false;
  bool in_process = false;  // --no-isolate: loaded laws too run in this process
  double run_timeout_s = 0.0;
  // Test seam, as BatchSettings::sample_hook_for_tests (the scenario named "<base>.<point>").
  std::function<void(const std::string& scenario, ControlLaw law, double t)> sample_hook_for_tests;
};

struct SweepProgress {
  std::size_t done = 0, total = 0;  // points of this invocation
  double elapsed_s = 0.0;
};

struct SweepResult {
  SweepOutputs outputs;
  std::size_t points_resumed = 0;  // finished by an earlier invocation
  std::size_t points_run = 0;      // finished by this one
  std::size_t runs_run = 0;
  double run_wall_s = 0.0;  // wall time of this invocation's runs
  unsigned jobs = 1;
  bool interrupted = false;
  double runs_per_second() const {
    return run_wall_s > 0.0 ? static_cast<double>(runs_run) / run_wall_s : 0.0;
  }
};

// Runs the points of the shard that have no point file yet and writes the outputs. Throws
// InputError (bad sweep, output directory of another sweep, corrupt point file) and OutputError
// (among others: an output directory of another command, folder_lock.hpp).
SweepResult RunSweep(const SweepDefinition& sweep, const SweepSettings& settings,
                     const std::function<void(const SweepProgress&)>& progress = nullptr);

// Combines the output directories of shards (or partial runs) of ONE sweep into `out_dir`, which
// then holds what the unsharded sweep writes. Every point must be present unless
// allow_incomplete; a point present twice must agree (timing aside). `out_dir` may be one of the
// inputs, not another command's folder. Its files are the inputs' content (links followed), so it
// stands alone. Throws InputError naming the directory and file at fault, OutputError.
SweepOutputs MergeSweeps(const std::vector<std::filesystem::path>& inputs,
                         const std::filesystem::path& out_dir, bool allow_incomplete = false);

}  // namespace cranebench
