// The plant's disturbance index (PulseIndex, DisturbanceIndex) against the definition it speeds up
// (AddPulses, Disturbances::Generalized / PayloadForce): bit for bit, at and around every pulse
// edge, on both sides, with overlapping pulses and signed zeros.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "plant/disturbances.hpp"

namespace cranebench {
namespace {

template <int N>
bool SameBits(const Eigen::Matrix<double, N, 1>& a, const Eigen::Matrix<double, N, 1>& b) {
  for (int c = 0; c < N; ++c) {
    if (std::bit_cast<std::uint64_t>(a[c]) != std::bit_cast<std::uint64_t>(b[c])) return false;
  }
  return true;
}

// Pulses of random starts, durations from 1e-4 s to 5 s (so many overlap), both shapes, peaks
// with signed zeros among them; a run of `count` pulses over 10 s.
template <int N>
std::vector<Pulse<N>> RandomPulses(std::size_t count, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> start(0.0, 10.0), log_duration(-4.0, 0.7), peak(-5.0, 5.0);
  std::vector<Pulse<N>> pulses(count);
  for (std::size_t i = 0; i < count; ++i) {
    Pulse<N>& p = pulses[i];
    // Some starts share an edge with another pulse's start or end.
    p.start_s = i % 7 == 3 ? pulses[i - 1].start_s + pulses[i - 1].duration_s : start(rng);
    p.duration_s = std::pow(10.0, log_duration(rng));
    p.shape = i % 2 == 0 ? PulseShape::kHalfSine : PulseShape::kRectangular;
    for (int c = 0; c < N; ++c) {
      const int kind = static_cast<int>(rng() % 6);
      p.peak[c] = kind == 0 ? 0.0 : kind == 1 ? -0.0 : peak(rng);
    }
  }
  return pulses;
}

// Every edge, the samples just around it, and random times; with constants that are +0, −0 or
// not zero.
template <int N>
void ExpectIndexIsTheDefinition(const std::vector<Pulse<N>>& pulses, std::mt19937_64& rng) {
  std::vector<double> times = {0.0, 10.0, 20.0, -1.0};
  for (const Pulse<N>& p : pulses) {
    for (double edge : {p.start_s, p.start_s + p.duration_s}) {
      times.push_back(edge);
      times.push_back(std::nextafter(edge, -INFINITY));
      times.push_back(std::nextafter(edge, INFINITY));
      times.push_back(std::nextafter(std::nextafter(edge, INFINITY), INFINITY));
    }
  }
  std::uniform_real_distribution<double> any_time(-0.5, 11.0);
  for (int k = 0; k < 2000; ++k) times.push_back(any_time(rng));
  const PulseIndex<N> index(pulses);
  using Vec = Eigen::Matrix<double, N, 1>;
  for (const Vec& constant : {Vec(Vec::Zero()), Vec(Vec::Constant(-0.0)), Vec(Vec::Ones())}) {
    for (double t : times) {
      for (PulseSide side : {PulseSide::kRight, PulseSide::kLeft}) {
        const Vec expected = AddPulses(constant, pulses, t, side);
        const Vec got = index.Add(constant, t, side);
        ASSERT_TRUE(SameBits(got, expected))
            << "t = " << t << " side " << (side == PulseSide::kLeft ? "left" : "right")
            << ": index " << got.transpose() << ", definition " << expected.transpose();
      }
    }
  }
}

TEST(DisturbanceIndex, EqualsTheDefinitionBitForBit) {
  std::mt19937_64 rng(7);
  for (std::size_t count : {0u, 1u, 3u, 8u, 9u, 40u, 400u}) {
    SCOPED_TRACE(count);
    ExpectIndexIsTheDefinition(RandomPulses<3>(count, rng), rng);
    ExpectIndexIsTheDefinition(RandomPulses<4>(count, rng), rng);
  }
}

// A −0 sum that a left-out pulse (envelope exactly 0) turns into +0 in the definition.
TEST(DisturbanceIndex, KeepsTheSignOfAZeroSum) {
  std::vector<Pulse<3>> pulses(20);
  for (std::size_t i = 0; i < pulses.size(); ++i) {
    pulses[i].start_s = static_cast<double>(i);
    pulses[i].duration_s = 0.5;
    pulses[i].peak = Vec3(-0.0, i == 0 ? 1.0 : -1.0, -0.0);
  }
  const PulseIndex<3> index(pulses);
  const Vec3 minus_zero = Vec3::Constant(-0.0);
  for (double t : {0.25, 5.25, 5.75}) {
    EXPECT_TRUE(SameBits(index.Add(minus_zero, t, PulseSide::kRight),
                         AddPulses(minus_zero, pulses, t, PulseSide::kRight)))
        << t;
  }
}

TEST(DisturbanceIndex, TotalIsTheDisturbancesTotal) {
  std::mt19937_64 rng(11);
  Disturbances d;
  d.constant_generalized = Vec4(0.5, -0.25, 0.0, 0.125);
  d.constant_payload_force_N = Vec3(1.0, 0.0, -2.0);
  d.generalized_pulses = RandomPulses<4>(50, rng);
  d.payload_pulses = RandomPulses<3>(50, rng);
  d.Validate();
  const DisturbanceIndex index(d);
  Mat34 jacobian;
  jacobian << 1, 0, 0.5, 0.25, 0, 1, -0.5, 0.75, 0.1, 0.2, 0.3, 0.4;
  std::uniform_real_distribution<double> any_time(0.0, 11.0);
  for (int k = 0; k < 2000; ++k) {
    const double t = any_time(rng);
    ASSERT_TRUE(SameBits(index.Total(t, jacobian), d.Total(t, jacobian))) << t;
    ASSERT_TRUE(
        SameBits(index.PayloadForce(t, PulseSide::kLeft), d.PayloadForce(t, PulseSide::kLeft)))
        << t;
  }
}

}  // namespace
}  // namespace cranebench
