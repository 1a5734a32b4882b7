// Recording one closed-loop run: a SampleSink that keeps the traced datasets of
// docs/design.md#outputs (every `trace_every`-th sample, row-major) and, always at the full rate,
// the channels the metrics need. The dataset table below is the single definition of the HDF5
// layout (names, units, columns); docs/outputs.md "HDF5 layout" documents it.
#pragma once

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "core/metrics.hpp"
#include "sim/closed_loop.hpp"

namespace cranebench {

struct TraceDatasetSpec {
  std::string_view name;
  std::string_view units;
  std::vector<std::string_view> columns;
};

// The traced datasets, in file order: t, q, qd, u_cmd, u, u_eq, u_sw, sigma, K, K_star, epsilon,
// psi, psi_hat, target, target_inertial, ship, payload_position, disturbance.
const std::vector<TraceDatasetSpec>& TraceDatasets();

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
  RunRecorder(int trace_every, long expected_samples, bool adaptive_gains);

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
