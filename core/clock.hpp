// The clocks the harness measures itself with: wall time on the monotonic clock, CPU time of one
// thread. Measurements only, never part of a result (no output file depends on them).
#pragma once

#include <chrono>

namespace cranebench {

// Seconds of steady_clock since `start`.
inline double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// CPU time of the calling thread (CLOCK_THREAD_CPUTIME_ID) in seconds: what encoding and writing
// cost, whatever else the machine runs. 0 if the clock cannot be read.
double ThreadCpuSeconds();

}  // namespace cranebench
