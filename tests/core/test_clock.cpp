// core/clock.hpp: the harness's two clocks (one definition for the runners, the tune and the
// outputs).
#include "core/clock.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <thread>

namespace cranebench {
namespace {

TEST(Clock, SecondsSinceCountsWallTimeOnTheSteadyClock) {
  const auto start = std::chrono::steady_clock::now();
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const double elapsed = SecondsSince(start);
  EXPECT_GE(elapsed, 0.020);  // sleep_for sleeps at least as long as asked
  EXPECT_LT(elapsed, 5.0);    // generous: a loaded machine may delay the wake-up
}

TEST(Clock, ThreadCpuSecondsCountsThisThreadsWorkNotItsSleep) {
  const double before = ThreadCpuSeconds();
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const double after_sleep = ThreadCpuSeconds();
  EXPECT_LT(after_sleep - before, 0.025);  // sleeping costs (almost) no CPU
  volatile double sink = 0.0;
  const auto start = std::chrono::steady_clock::now();
  while (SecondsSince(start) < 0.05) sink = sink + std::sqrt(sink + 1.0);
  EXPECT_GT(ThreadCpuSeconds() - after_sleep, 0.0);
}

}  // namespace
}  // namespace cranebench
