#include "sim/run_recorder.hpp"

#include <algorithm>
#include <utility>

namespace cranebench {

const std::vector<TraceDatasetSpec>& TraceDatasets() {
  static const std::vector<TraceDatasetSpec> specs = {
      {"t", "s", {"t"}},
      {"q", "m, m, rad, rad", {"x", "y", "delta", "theta"}},
      {"qd", "m/s, m/s, rad/s, rad/s", {"x_rate", "y_rate", "delta_rate", "theta_rate"}},
      {"u_cmd", "N", {"ux", "uy"}},
      {"u", "N", {"ux", "uy"}},
      {"u_eq", "N", {"ux", "uy"}},
      {"u_sw", "N", {"ux", "uy"}},
      {"sigma", "m/s", {"sigma1", "sigma2"}},
      {"K", "N", {"K"}},
      {"K_star", "N", {"K_star"}},
      {"epsilon", "m/s", {"epsilon"}},
      {"psi", "m/s^2", {"psi1", "psi2"}},
      {"psi_hat", "m/s^2", {"psi_hat1", "psi_hat2"}},
      {"target",
       "m, m, m/s, m/s, m/s^2, m/s^2",
       {"x_d", "y_d", "x_d_rate", "y_d_rate", "x_d_acc", "y_d_acc"}},
      {"target_inertial", "m", {"X_d", "Y_d"}},
      {"ship",
       "rad, rad/s, rad/s^2, rad, rad/s, rad/s^2, m, m/s, m/s^2",
       {"roll", "roll_rate", "roll_acc", "pitch", "pitch_rate", "pitch_acc", "heave", "heave_rate",
        "heave_acc"}},
      {"payload_position", "m", {"X", "Y", "Z"}},
      {"disturbance",
       "N, N, N, N, N, N*m, N*m",
       {"Fx", "Fy", "Fz", "Qx", "Qy", "Qdelta", "Qtheta"}},
  };
  return specs;
}

RunRecorder::RunRecorder(int trace_every, long expected_samples, bool adaptive_gains)
    : trace_every_(trace_every), adaptive_(adaptive_gains) {
  const auto n = static_cast<std::size_t>(std::max(0L, expected_samples));
  for (auto* v : {&t_, &delta_, &theta_, &ex_, &ey_, &ux_, &uy_}) v->reserve(n);
  if (adaptive_) {
    k_star_.reserve(n);
    k_.reserve(n);
  }
  if (trace_every_ > 0) {
    const std::size_t rows = n / static_cast<std::size_t>(trace_every_) + 1;
    for (const TraceDatasetSpec& spec : TraceDatasets()) {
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
    auto put = [](TraceDataset& d, std::initializer_list<double> values) {
      d.data.insert(d.data.end(), values);
    };
    const ControlOutput& c = r.control;
    const ShipState& s = r.ship;
    std::size_t i = 0;
    put(datasets_[i++], {r.t});
    put(datasets_[i++], {r.q[0], r.q[1], r.q[2], r.q[3]});
    put(datasets_[i++], {r.qd[0], r.qd[1], r.qd[2], r.qd[3]});
    put(datasets_[i++], {c.u_cmd[0], c.u_cmd[1]});
    put(datasets_[i++], {r.u_applied[0], r.u_applied[1]});
    put(datasets_[i++], {c.u_eq[0], c.u_eq[1]});
    put(datasets_[i++], {c.u_sw[0], c.u_sw[1]});
    put(datasets_[i++], {c.sigma[0], c.sigma[1]});
    put(datasets_[i++], {c.k_N});
    put(datasets_[i++], {c.k_star_N});
    put(datasets_[i++], {c.epsilon});
    put(datasets_[i++], {c.psi[0], c.psi[1]});
    put(datasets_[i++], {c.psi_hat[0], c.psi_hat[1]});
    const ReferenceSample& ref = r.reference;
    put(datasets_[i++], {ref.position[0], ref.position[1], ref.velocity[0], ref.velocity[1],
                         ref.acceleration[0], ref.acceleration[1]});
    put(datasets_[i++], {ref.inertial[0], ref.inertial[1]});
    put(datasets_[i++], {s.roll, s.roll_rate, s.roll_acc, s.pitch, s.pitch_rate, s.pitch_acc,
                         s.heave, s.heave_rate, s.heave_acc});
    put(datasets_[i++], {r.payload_position[0], r.payload_position[1], r.payload_position[2]});
    put(datasets_[i++], {r.payload_force[0], r.payload_force[1], r.payload_force[2],
                         r.disturbance[0], r.disturbance[1], r.disturbance[2], r.disturbance[3]});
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
