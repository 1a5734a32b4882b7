#include "plant/disturbances.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <utility>

#include "core/error.hpp"
#include "core/format.hpp"

namespace cranebench {

template <int N>
double Pulse<N>::Envelope(double t, PulseSide side) const {
  const double tau = t - start_s;
  if (side == PulseSide::kRight ? (tau < 0.0 || tau >= duration_s)
                                : (tau <= 0.0 || tau > duration_s)) {
    return 0.0;
  }
  if (shape == PulseShape::kRectangular) return 1.0;
  return std::sin(std::numbers::pi * tau / duration_s);
}

template struct Pulse<3>;
template struct Pulse<4>;

Vec4 Disturbances::Generalized(double t, PulseSide side) const {
  return AddPulses(constant_generalized, generalized_pulses, t, side);
}

Vec3 Disturbances::PayloadForce(double t, PulseSide side) const {
  return AddPulses(constant_payload_force_N, payload_pulses, t, side);
}

namespace {

// Up to this many pulses AddPulses is as fast as the index (the shipped scenarios have one).
constexpr std::size_t kDirectSumPulses = 8;

// The end of a pulse's candidate span: start + duration rounded, then 4 ulps later, so that every
// t with t − start ≤ duration in floating point (what Envelope tests) lies at or before it.
double WidenedEnd(double start, double duration) {
  double end = start + duration;
  for (int k = 0; k < 4; ++k) end = std::nextafter(end, INFINITY);
  return end;
}

}  // namespace

template <int N>
PulseIndex<N>::PulseIndex(std::vector<Pulse<N>> pulses) : pulses_(std::move(pulses)) {
  for (const Pulse<N>& p : pulses_) {
    for (int c = 0; c < N; ++c) positive_peaks_[c] += std::signbit(p.peak[c]) ? 0 : 1;
  }
  if (pulses_.size() <= kDirectSumPulses) return;
  for (const Pulse<N>& p : pulses_) {
    edges_.push_back(p.start_s);
    edges_.push_back(WidenedEnd(p.start_s, p.duration_s));
  }
  std::sort(edges_.begin(), edges_.end());
  edges_.erase(std::unique(edges_.begin(), edges_.end()), edges_.end());
  leaves_ = 1;
  while (leaves_ < 2 * edges_.size() + 1) leaves_ *= 2;
  nodes_.resize(2 * leaves_);
  for (std::size_t i = 0; i < pulses_.size(); ++i) {
    // Slots first..last inclusive: from the start's edge to the widened end's edge.
    std::size_t lo = Slot(pulses_[i].start_s) + leaves_;
    std::size_t hi = Slot(WidenedEnd(pulses_[i].start_s, pulses_[i].duration_s)) + leaves_ + 1;
    for (; lo < hi; lo /= 2, hi /= 2) {
      if (lo % 2 == 1) nodes_[lo++].push_back(static_cast<std::uint32_t>(i));
      if (hi % 2 == 1) nodes_[--hi].push_back(static_cast<std::uint32_t>(i));
    }
  }
}

template <int N>
std::size_t PulseIndex<N>::Slot(double t) const {
  // Slot 2j + 1 is edge j itself, slot 2j the gap before it (2·edges: after the last).
  const auto j =
      static_cast<std::size_t>(std::lower_bound(edges_.begin(), edges_.end(), t) - edges_.begin());
  return j < edges_.size() && edges_[j] == t ? 2 * j + 1 : 2 * j;
}

template <int N>
Eigen::Matrix<double, N, 1> PulseIndex<N>::Add(Eigen::Matrix<double, N, 1> out, double t,
                                               PulseSide side) const {
  if (pulses_.size() <= kDirectSumPulses) return AddPulses(out, pulses_, t, side);
  std::vector<std::uint32_t> candidates;
  for (std::size_t node = Slot(t) + leaves_; node >= 1; node /= 2) {
    candidates.insert(candidates.end(), nodes_[node].begin(), nodes_[node].end());
  }
  std::sort(candidates.begin(), candidates.end());  // the list's order of summation
  std::array<std::size_t, N> positive{};
  for (const std::uint32_t i : candidates) {
    const Pulse<N>& p = pulses_[i];
    out += p.Envelope(t, side) * p.peak;
    for (int c = 0; c < N; ++c) positive[c] += std::signbit(p.peak[c]) ? 0 : 1;
  }
  // A pulse left out adds 0·peak: +0 for a peak without sign bit, which turns a −0 sum into +0.
  for (int c = 0; c < N; ++c) {
    if (out[c] == 0.0 && std::signbit(out[c]) && positive[c] < positive_peaks_[c]) out[c] = 0.0;
  }
  return out;
}

template class PulseIndex<3>;
template class PulseIndex<4>;

DisturbanceIndex::DisturbanceIndex(const Disturbances& d)
    : constant_generalized_(d.constant_generalized),
      constant_payload_force_N_(d.constant_payload_force_N),
      generalized_(d.generalized_pulses),
      payload_(d.payload_pulses) {}

std::vector<double> Disturbances::Breakpoints() const {
  std::vector<double> out;
  for (const auto& p : generalized_pulses) {
    out.push_back(p.start_s);
    out.push_back(p.start_s + p.duration_s);
  }
  for (const auto& p : payload_pulses) {
    out.push_back(p.start_s);
    out.push_back(p.start_s + p.duration_s);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

namespace {

template <int N>
void ValidatePulses(const std::vector<Pulse<N>>& pulses, const std::string& name) {
  for (std::size_t i = 0; i < pulses.size(); ++i) {
    const auto& p = pulses[i];
    const std::string prefix = name + "/" + std::to_string(i) + "/";
    if (!std::isfinite(p.start_s) || p.start_s < 0.0) {
      throw ParameterError(prefix + "start_s", "must be >= 0, got " + FormatNumber(p.start_s));
    }
    if (!std::isfinite(p.duration_s) || !(p.duration_s > 0.0)) {
      throw ParameterError(prefix + "duration_s", "must be > 0, got " + FormatNumber(p.duration_s));
    }
    if (!p.peak.allFinite()) throw ParameterError(prefix + "peak", "must be finite");
  }
}

}  // namespace

void Disturbances::Validate() const {
  if (!constant_generalized.allFinite()) {
    throw ParameterError("constant_generalized", "must be finite");
  }
  if (!constant_payload_force_N.allFinite()) {
    throw ParameterError("constant_payload_force_N", "must be finite");
  }
  ValidatePulses(generalized_pulses, "generalized_pulses");
  ValidatePulses(payload_pulses, "payload_pulses");
}

}  // namespace cranebench
