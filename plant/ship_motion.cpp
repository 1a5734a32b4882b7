#include "plant/ship_motion.hpp"

#include <cmath>
#include <numbers>

#include "core/sincos.hpp"
#include "plant/ship_table.hpp"

namespace cranebench {
namespace {

struct ChannelSample {
  double value, rate, acc;
};

std::vector<ShipMotion::CompiledHarmonic> Compile(const MotionChannel& channel) {
  std::vector<ShipMotion::CompiledHarmonic> out;
  for (const Harmonic& h : channel.harmonics) {
    const double w = 2.0 * std::numbers::pi * h.frequency_hz;
    out.push_back({w, h.phase_rad, h.amplitude, h.amplitude * w, h.amplitude * w * w});
  }
  return out;
}

ChannelSample Evaluate(double offset, const std::vector<ShipMotion::CompiledHarmonic>& harmonics,
                       double t) {
  ChannelSample out{offset, 0.0, 0.0};
  for (const ShipMotion::CompiledHarmonic& h : harmonics) {
    const auto [s, c] = SinCos(h.omega * t + h.phase);
    out.value += h.amplitude * s;
    out.rate += h.amplitude_omega * c;
    out.acc -= h.amplitude_omega2 * s;
  }
  return out;
}

bool IsStill(const MotionChannel& c) {
  for (const Harmonic& h : c.harmonics) {
    if (h.amplitude != 0.0 && h.frequency_hz != 0.0) return false;
  }
  return true;
}

bool SameFrequencies(const MotionChannel& a, const MotionChannel& b) {
  if (a.harmonics.size() != b.harmonics.size()) return false;
  for (std::size_t k = 0; k < a.harmonics.size(); ++k) {
    if (a.harmonics[k].frequency_hz != b.harmonics[k].frequency_hz) return false;
  }
  return true;
}

}  // namespace

ShipMotion::ShipMotion(MotionChannel roll, MotionChannel pitch, MotionChannel heave)
    : roll_(std::move(roll)), pitch_(std::move(pitch)), heave_(std::move(heave)) {
  still_ = IsStill(roll_) && IsStill(pitch_) && IsStill(heave_);
  compiled_[0] = Compile(roll_);
  compiled_[1] = Compile(pitch_);
  compiled_[2] = Compile(heave_);
  // The shared-frequency path when at least two channels have harmonics and all of those have
  // the same frequencies in the same order.
  const MotionChannel* channels[3] = {&roll_, &pitch_, &heave_};
  const MotionChannel* reference = nullptr;
  int with_harmonics = 0;
  bool same = true;
  for (const MotionChannel* c : channels) {
    if (c->harmonics.empty()) continue;
    ++with_harmonics;
    if (reference == nullptr) {
      reference = c;
    } else {
      same = same && SameFrequencies(*reference, *c);
    }
  }
  if (with_harmonics < 2 || !same) return;
  shared_.resize(reference->harmonics.size());
  for (std::size_t k = 0; k < shared_.size(); ++k) {
    SharedFrequency& f = shared_[k];
    f.omega = 2.0 * std::numbers::pi * reference->harmonics[k].frequency_hz;
    for (int c = 0; c < 3; ++c) {
      const bool has = !channels[c]->harmonics.empty();
      const Harmonic h = has ? channels[c]->harmonics[k] : Harmonic{};
      f.p[c] = h.amplitude * std::cos(h.phase_rad);
      f.q[c] = h.amplitude * std::sin(h.phase_rad);
    }
  }
}

ShipMotion::ShipMotion(std::shared_ptr<const ShipTable> table) : table_(std::move(table)) {
  still_ = table_ == nullptr;
}

ShipMotion ShipMotion::SeaState3() {
  constexpr double kDeg = std::numbers::pi / 180.0;
  MotionChannel roll{0.0, {{2.0 * kDeg, 0.125, 0.0}, {0.5 * kDeg, 0.25, 0.7}}};
  MotionChannel pitch{0.0, {{1.5 * kDeg, 0.10, 0.3}, {0.4 * kDeg, 0.20, 1.1}}};
  return ShipMotion(std::move(roll), std::move(pitch), MotionChannel{});
}

ShipState ShipMotion::Sample(double t) const {
  if (table_ != nullptr) return table_->Sample(t);
  if (!shared_.empty()) {
    double value[3] = {roll_.offset, pitch_.offset, heave_.offset};
    double rate[3] = {0.0, 0.0, 0.0}, acc[3] = {0.0, 0.0, 0.0};
    for (const SharedFrequency& f : shared_) {
      const auto [s, c] = SinCos(f.omega * t);
      for (int k = 0; k < 3; ++k) {
        const double v = f.p[k] * s + f.q[k] * c;
        value[k] += v;
        rate[k] += f.omega * (f.p[k] * c - f.q[k] * s);
        acc[k] -= f.omega * f.omega * v;
      }
    }
    return ShipState{value[0], rate[0],  acc[0],  value[1], rate[1],
                     acc[1],   value[2], rate[2], acc[2]};
  }
  const ChannelSample r = Evaluate(roll_.offset, compiled_[0], t);
  const ChannelSample p = Evaluate(pitch_.offset, compiled_[1], t);
  const ChannelSample z = Evaluate(heave_.offset, compiled_[2], t);
  return ShipState{r.value, r.rate, r.acc, p.value, p.rate, p.acc, z.value, z.rate, z.acc};
}

}  // namespace cranebench
