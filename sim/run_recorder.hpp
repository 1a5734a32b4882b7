// Recording one closed-loop run: a SampleSink that keeps the traced datasets of
// docs/design.md#outputs (every `trace_every`-th sample, row-major) and, always at the full rate,
// the channels the metrics need. TraceDatasets() is the single definition of the HDF5 layout of a
// run (names, units, columns, shapes, what each holds and how it is recorded); docs/outputs.md
// "HDF5 layout" documents it, and a test fails when the two disagree.
#pragma once

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "core/metrics.hpp"
#include "sim/closed_loop.hpp"

namespace cranebench {

// Which runs put values into a dataset; the others record zeros there (every dataset is written
// for every run, so that every group has the same layout).
enum class TraceSource {
  kEveryRun,      // the plant, the reference and the applied force: passive runs included
  kLawSignals,    // what a control law computes: zero in passive runs
  kAdaptiveGain,  // the adaptive gain (18): zhu-khayati-asmc and proposed-asmc only
};

// One traced dataset: the single definition of its name, its `units` and `columns` attributes,
// its shape, what it holds (README "HDF5 layout" is checked against these, tests/sim), and how
// one row is taken from a sample.
struct TraceDatasetSpec {
  std::string_view name;
  std::string_view units;
  std::vector<std::string_view> columns;
  bool one_dimensional;  // (N) rather than (N, columns): the time vector
  TraceSource source;
  std::string_view description;
  // Writes the row of `record`: exactly columns.size() values at `row`. Null for a loaded law's
  // signal, whose row is SampleRecord::law_signals from law_signal_offset.
  void (*record)(const SampleRecord& record, double* row);
  // A loaded law's signal (controllers/plugin_law.hpp): the dataset law_signals/<name>.
  bool law_signal = false;
  std::size_t law_signal_offset = 0;
};

// The words README "HDF5 layout" uses for a TraceSource in its "recorded by" column.
std::string_view TraceSourceText(TraceSource source);

// The traced datasets, in file order: t, q, qd, u_cmd, u, u_eq, u_sw, sigma, K, K_star, epsilon,
// psi, psi_hat, target, target_inertial, ship, payload_position, disturbance.
const std::vector<TraceDatasetSpec>& TraceDatasets();
// The datasets of a run of `law`: TraceDatasets(), then for a loaded law one per declared signal
// (law_signals/<name>, its unit, source kLawSignals), in declaration order.
const std::vector<TraceDatasetSpec>& TraceDatasetsOf(ControlLaw law);

struct TraceDataset {
  const TraceDatasetSpec* spec;
  std::vector<double> data;  // rows × spec->columns.size(), row-major
  std::size_t rows() const {
    return spec->columns.empty() ? 0 : data.size() / spec->columns.size();
  }
};

class RunRecorder : public SampleSink {
 public:
  // trace_every = 0 records no trace (metrics only). expected_samples reserves memory once.
  RunRecorder(int trace_every, long expected_samples, bool adaptive_gains,
              ControlLaw law = ControlLaw::kPassive);

  void OnSample(const SampleRecord& r) override;

  const std::vector<TraceDataset>& datasets() const { return datasets_; }
  RunMetrics ComputeMetrics(const std::vector<double>& window_starts_s, double end_time_s) const;
  // Hands the trace over (the recorder keeps none afterwards), e.g. to encode and free it dataset
  // by dataset.
  std::vector<TraceDataset> TakeTrace();

 private:
  int trace_every_;
  bool adaptive_;
  long count_ = 0;
  std::vector<TraceDataset> datasets_;
  // Full-rate metric channels.
  std::vector<double> t_, delta_, theta_, ex_, ey_, ux_, uy_, k_star_, k_;
};

}  // namespace cranebench
