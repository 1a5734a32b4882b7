#include "sim/run_recorder.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <cstddef>
#include <mutex>
#include <utility>

#include "controllers/plugin_law.hpp"

namespace cranebench {

namespace {

// Copies n values to a row.
template <std::size_t n>
void Put(double* row, const std::array<double, n>& values) {
  std::copy(values.begin(), values.end(), row);
}

void PutVec2(double* row, const Vec2& v) {
  Put<2>(row, {v[0], v[1]});
}

}  // namespace

std::string_view TraceSourceText(TraceSource source) {
  switch (source) {
    case TraceSource::kEveryRun:
      return "every run";
    case TraceSource::kLawSignals:
      return "every law (0 when passive)";
    case TraceSource::kAdaptiveGain:
      return "adaptive laws (0 otherwise)";
  }
  return "?";
}

const std::vector<TraceDatasetSpec>& TraceDatasets() {
  using S = SampleRecord;
  constexpr TraceSource kRun = TraceSource::kEveryRun;
  constexpr TraceSource kLaw = TraceSource::kLawSignals;
  constexpr TraceSource kAdaptive = TraceSource::kAdaptiveGain;
  // A table: one dataset per entry, laid out by hand (clang-format would put every field on a
  // line of its own).
  // clang-format off
  static const std::vector<TraceDatasetSpec> specs = {
      {"t", "s", {"t"}, true, kRun, "sample instant t_k = k T_s",
       [](const S& r, double* row) { row[0] = r.t; }},
      {"q", "m, m, rad, rad", {"x", "y", "delta", "theta"}, false, kRun,
       "trolley position and swing angles",
       [](const S& r, double* row) { Put<4>(row, {r.q[0], r.q[1], r.q[2], r.q[3]}); }},
      {"qd", "m/s, m/s, rad/s, rad/s", {"x_rate", "y_rate", "delta_rate", "theta_rate"}, false,
       kRun, "their rates",
       [](const S& r, double* row) { Put<4>(row, {r.qd[0], r.qd[1], r.qd[2], r.qd[3]}); }},
      {"u_cmd", "N", {"ux", "uy"}, false, kLaw, "commanded force, before the actuator",
       [](const S& r, double* row) { PutVec2(row, r.control.u_cmd); }},
      {"u", "N", {"ux", "uy"}, false, kLaw,
       "applied force (limited, rate-limited, delayed: sim/actuator.hpp)",
       [](const S& r, double* row) { PutVec2(row, r.u_applied); }},
      {"u_eq", "N", {"ux", "uy"}, false, kLaw, "equivalent part of the command",
       [](const S& r, double* row) { PutVec2(row, r.control.u_eq); }},
      {"u_sw", "N", {"ux", "uy"}, false, kLaw, "switching part of the command",
       [](const S& r, double* row) { PutVec2(row, r.control.u_sw); }},
      {"sigma", "m/s", {"sigma1", "sigma2"}, false, kLaw, "sliding variable σ (13)",
       [](const S& r, double* row) { PutVec2(row, r.control.sigma); }},
      {"K", "N", {"K"}, false, kAdaptive, "switching gain K (18)",
       [](const S& r, double* row) { row[0] = r.control.k_N; }},
      {"K_star", "N", {"K_star"}, false, kAdaptive, "adaptive gain K* (18)",
       [](const S& r, double* row) { row[0] = r.control.k_star_N; }},
      {"epsilon", "m/s", {"epsilon"}, false, kAdaptive, "boundary ε = c_ε T_s K (18)",
       [](const S& r, double* row) { row[0] = r.control.epsilon; }},
      {"psi", "m/s^2", {"psi1", "psi2"}, false, kLaw, "Ψ (16)",
       [](const S& r, double* row) { PutVec2(row, r.control.psi); }},
      {"psi_hat", "m/s^2", {"psi_hat1", "psi_hat2"}, false, kLaw,
       "the estimate Ψ̂ (21); Ψ but for proposed-asmc",
       [](const S& r, double* row) { PutVec2(row, r.control.psi_hat); }},
      {"target", "m, m, m/s, m/s, m/s^2, m/s^2",
       {"x_d", "y_d", "x_d_rate", "y_d_rate", "x_d_acc", "y_d_acc"}, false, kRun,
       "crane-frame target, its rates and accelerations",
       [](const S& r, double* row) {
         const ReferenceSample& ref = r.reference;
         Put<6>(row, {ref.position[0], ref.position[1], ref.velocity[0], ref.velocity[1],
                      ref.acceleration[0], ref.acceleration[1]});
       }},
      {"target_inertial", "m", {"X_d", "Y_d"}, false, kRun, "inertial target (35)",
       [](const S& r, double* row) { PutVec2(row, r.reference.inertial); }},
      {"ship", "rad, rad/s, rad/s^2, rad, rad/s, rad/s^2, m, m/s, m/s^2",
       {"roll", "roll_rate", "roll_acc", "pitch", "pitch_rate", "pitch_acc", "heave", "heave_rate",
        "heave_acc"}, false, kRun,
       "ship roll, pitch and heave with their rates and accelerations",
       [](const S& r, double* row) {
         const ShipState& s = r.ship;
         Put<9>(row, {s.roll, s.roll_rate, s.roll_acc, s.pitch, s.pitch_rate, s.pitch_acc, s.heave,
                      s.heave_rate, s.heave_acc});
       }},
      {"payload_position", "m", {"X", "Y", "Z"}, false, kRun, "inertial payload position",
       [](const S& r, double* row) {
         Put<3>(row, {r.payload_position[0], r.payload_position[1], r.payload_position[2]});
       }},
      {"disturbance", "N, N, N, N, N, N*m, N*m", {"Fx", "Fy", "Fz", "Qx", "Qy", "Qdelta", "Qtheta"},
       false, kRun, "payload force F (inertial) and generalized Q_d = Δ + J_lᵀ F",
       [](const S& r, double* row) {
         Put<7>(row, {r.payload_force[0], r.payload_force[1], r.payload_force[2], r.disturbance[0],
                      r.disturbance[1], r.disturbance[2], r.disturbance[3]});
       }},
  };
  // clang-format on
  return specs;
}

const std::vector<TraceDatasetSpec>& TraceDatasetsOf(ControlLaw law) {
  const PluginLaw* plugin = LawOf(law).plugin;
  if (plugin == nullptr || plugin->signals.empty()) return TraceDatasets();
  // One list per loaded law, made once and never freed (laws are never unloaded). Read without a
  // lock once made: a worker process forked while another thread held the lock would wait for it
  // forever (harness/batch/isolated_run.cpp makes the list before it forks).
  static std::array<std::atomic<const std::vector<TraceDatasetSpec>*>, 256> lists{};
  static std::mutex mutex;
  std::atomic<const std::vector<TraceDatasetSpec>*>& slot =
      lists.at(static_cast<std::size_t>(law.index()));
  if (const auto* made = slot.load(std::memory_order_acquire)) return *made;
  std::lock_guard<std::mutex> lock(mutex);
  if (const auto* made = slot.load(std::memory_order_relaxed)) return *made;
  auto* list = new std::vector<TraceDatasetSpec>(TraceDatasets());
  for (const PluginSignal& signal : plugin->signals) {
    TraceDatasetSpec spec{signal.name, signal.unit, signal.columns, false, TraceSource::kLawSignals,
                          signal.doc,  nullptr};
    spec.law_signal = true;
    spec.law_signal_offset = signal.offset;
    list->push_back(std::move(spec));
  }
  slot.store(list, std::memory_order_release);
  return *list;
}

RunRecorder::RunRecorder(int trace_every, long expected_samples, bool adaptive_gains,
                         ControlLaw law)
    : trace_every_(trace_every), adaptive_(adaptive_gains) {
  const auto n = static_cast<std::size_t>(std::max(0L, expected_samples));
  for (auto* v : {&t_, &delta_, &theta_, &ex_, &ey_, &ux_, &uy_}) v->reserve(n);
  if (adaptive_) {
    k_star_.reserve(n);
    k_.reserve(n);
  }
  if (trace_every_ > 0) {
    const std::size_t rows = n / static_cast<std::size_t>(trace_every_) + 1;
    for (const TraceDatasetSpec& spec : TraceDatasetsOf(law)) {
      TraceDataset d{&spec, {}};
      d.data.reserve(rows * spec.columns.size());
      datasets_.push_back(std::move(d));
    }
  }
}

void RunRecorder::OnSample(const SampleRecord& r) {
  t_.push_back(r.t);
  delta_.push_back(r.q[kDelta]);
  theta_.push_back(r.q[kTheta]);
  ex_.push_back(r.q[kX] - r.reference.position[0]);
  ey_.push_back(r.q[kY] - r.reference.position[1]);
  ux_.push_back(r.u_applied[0]);
  uy_.push_back(r.u_applied[1]);
  if (adaptive_) {
    k_star_.push_back(r.control.k_star_N);
    k_.push_back(r.control.k_N);
  }
  if (trace_every_ > 0 && count_ % trace_every_ == 0) {
    for (TraceDataset& d : datasets_) {
      const std::size_t end = d.data.size();
      d.data.resize(end + d.spec->columns.size());
      if (d.spec->record != nullptr) {
        d.spec->record(r, d.data.data() + end);
      } else {
        std::copy_n(r.law_signals.begin() + static_cast<std::ptrdiff_t>(d.spec->law_signal_offset),
                    d.spec->columns.size(), d.data.begin() + static_cast<std::ptrdiff_t>(end));
      }
    }
  }
  ++count_;
}

RunMetrics RunRecorder::ComputeMetrics(const std::vector<double>& window_starts_s,
                                       double end_time_s) const {
  MetricsInput in;
  in.time_s = t_;
  in.delta_rad = delta_;
  in.theta_rad = theta_;
  in.tracking_error_x_m = ex_;
  in.tracking_error_y_m = ey_;
  in.force_x_N = ux_;
  in.force_y_N = uy_;
  in.k_star_N = k_star_;
  in.k_N = k_;
  in.window_starts_s = window_starts_s;
  in.end_time_s = end_time_s;
  return ComputeRunMetrics(in);
}

std::vector<TraceDataset> RunRecorder::TakeTrace() {
  trace_every_ = 0;  // later samples, if any, are not traced: there is nothing to append them to
  return std::exchange(datasets_, {});
}

}  // namespace cranebench
