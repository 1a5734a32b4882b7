// The outputs of `cranebench run` (and of each traced sweep point): one HDF5 trace file with a
// group per run (docs/outputs.md), metrics.json and metrics.csv. Written under temporary names
// and put in place together by one OutputCommit (output_commit.hpp), so a reader sees the previous
// outputs or the new ones, never a partial file.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/metrics.hpp"
#include "output/folder_lock.hpp"
#include "output/h5_writer.hpp"
#include "scenarios/reader/scenario.hpp"
#include "sim/run_recorder.hpp"

namespace cranebench {

// One finished run as every output names it.
struct RunSummary {
  std::string scenario, controller, gains;
  RunOutcome outcome;
  RunMetrics metrics;
};

std::string_view StatusName(RunStatus status);

// The text outputs (also read back by the sweep store and the tests).
std::string MetricsJson(const std::vector<RunSummary>& runs);
// MetricsJson's "runs" array, built (parsing MetricsJson's text back into an ordered_json costs
// O(metrics²): ordered_json searches an object's keys for every key it inserts).
nlohmann::ordered_json MetricsJsonRuns(const std::vector<RunSummary>& runs);
std::string MetricsCsv(const std::vector<RunSummary>& runs);
std::string MetricsTable(const std::vector<RunSummary>& runs);

// A run's traces encoded for the file (TraceDatasets() order), on the worker that simulated it.
struct EncodedRun {
  std::vector<EncodedDataset> datasets;  // empty: the run kept no trace
  std::string error;                     // why encoding failed (then writing it throws)
  double cpu_s = 0.0;                    // thread CPU time the encoding took
};

// Encodes and frees the trace dataset by dataset; failures are returned in `error`.
EncodedRun EncodeTrace(std::vector<TraceDataset> trace);

// The group /runs/<scenario>/<controller> of one run: its datasets and attributes.
void WriteRunGroup(H5File& file, const Scenario& scenario, const GainSet& gains, ControlLaw law,
                   const RunSummary& summary, const EncodedRun& encoded);

// The output folder of one invocation: traces.h5 (optional), metrics.json, metrics.csv.
// Construction creates the folder, takes its lock and refuses a folder of another command
// (folder_lock.hpp; `lock` false for a sweep point's trace folder, which its point's lock covers),
// removes the temporaries of processes that
// no longer run, and creates every temporary, so an unwritable folder fails before any run. Write
// stores a run (one thread at a time, in the outputs' order). Commit puts all the files in place in
// one OutputCommit (output_commit.hpp): all of them or none, and without traces an earlier
// traces.h5 is removed in the same step. Destroying an uncommitted writer leaves the folder as it
// was.
class RunOutputWriter {
 public:
  RunOutputWriter(std::filesystem::path out_dir, bool write_traces, bool lock = true);

  std::filesystem::path traces_file() const { return out_dir_ / "traces.h5"; }
  std::filesystem::path metrics_json() const { return out_dir_ / "metrics.json"; }
  std::filesystem::path metrics_csv() const { return out_dir_ / "metrics.csv"; }
  bool writes_traces() const { return h5_.has_value(); }

  void Write(const Scenario& scenario, const GainSet& gains, ControlLaw law,
             const RunSummary& summary, const EncodedRun& encoded);
  void Commit(const std::vector<RunSummary>& runs);

 private:
  std::filesystem::path out_dir_;
  std::optional<FolderLock> lock_;
  std::optional<TemporaryOutputFile> json_, csv_;
  std::optional<H5File> h5_;
};

}  // namespace cranebench
