// examples/laws/broken.c: each failure mode at the time it was given and not before (the
// isolation tests of the host rely on it). The crashing modes run in a child process: death tests
// for the segmentation fault and abort(), a fork killed after a second for the endless loop.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>

#include "law_library.hpp"

namespace cranebench::law_test {
namespace {

const cranebench_law* Broken() {
  static const cranebench_law* law = OpenLaw(CRANEBENCH_LAW_BROKEN);
  return law;
}

cranebench_crane Crane() {
  cranebench_crane c{};
  c.trolley_mass_kg = 3.0, c.payload_mass_kg = 0.73, c.rope_length_m = 0.32;
  c.crane_height_m = 0.9, c.gravity_mps2 = 9.81, c.coulomb_smoothing_mps = 1e-3;
  return c;
}

// Steps at t = 0, 0.1, ..., up to `until_s` (the laws of these tests break at 0.5 s); the first
// status other than OK, or OK.
int StepUntil(double until_s, LawRun* run) {
  int status = CRANEBENCH_OK;
  for (int k = 0; k * 0.1 <= until_s + 1e-9 && status == CRANEBENCH_OK; ++k) {
    cranebench_measurement m{};
    m.t_s = k * 0.1;
    status = run->Step(m, cranebench_reference{});
  }
  return status;
}

std::vector<double> Gains(double mode) {
  return {mode, 0.5};
}

TEST(Broken, FineModeIsThePassiveCrane) {
  const cranebench_law* law = Broken();
  ASSERT_NE(law, nullptr);
  EXPECT_EQ(DefaultGains(*law), Gains(0.0));
  LawRun run(*law, Gains(0.0));
  ASSERT_EQ(run.Init(Crane()), CRANEBENCH_OK);
  EXPECT_EQ(StepUntil(2.0, &run), CRANEBENCH_OK);
  EXPECT_EQ(run.output().force_N[0], 0.0);
  EXPECT_EQ(run.signals()[0], 21.0);  // 21 steps
}

TEST(Broken, NanForceFromAtS) {
  const cranebench_law* law = Broken();
  ASSERT_NE(law, nullptr);
  LawRun run(*law, Gains(1.0));
  ASSERT_EQ(run.Init(Crane()), CRANEBENCH_OK);
  EXPECT_EQ(StepUntil(0.4, &run), CRANEBENCH_OK);
  EXPECT_TRUE(std::isfinite(run.output().force_N[0]));
  EXPECT_EQ(StepUntil(0.5, &run), CRANEBENCH_OK);
  EXPECT_TRUE(std::isnan(run.output().force_N[0]));
}

TEST(Broken, FailsWithAMessageFromAtS) {
  const cranebench_law* law = Broken();
  ASSERT_NE(law, nullptr);
  LawRun run(*law, Gains(5.0));
  ASSERT_EQ(run.Init(Crane()), CRANEBENCH_OK);
  EXPECT_EQ(StepUntil(0.4, &run), CRANEBENCH_OK);
  EXPECT_EQ(StepUntil(1.0, &run), CRANEBENCH_FAILED);
  EXPECT_EQ(run.message(), "broken: failed on purpose at t = 0.5 s");
}

TEST(Broken, RefusesAFractionalMode) {
  const cranebench_law* law = Broken();
  ASSERT_NE(law, nullptr);
  LawRun run(*law, Gains(1.5));
  EXPECT_EQ(run.Init(Crane()), CRANEBENCH_FAILED);
  EXPECT_EQ(run.message(), "mode: must be a whole number 0-5");
}

TEST(BrokenDeathTest, SegfaultsAndAbortsFromAtS) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  const cranebench_law* law = Broken();
  ASSERT_NE(law, nullptr);
  for (double mode : {2.0, 3.0}) {
    LawRun run(*law, Gains(mode));
    ASSERT_EQ(run.Init(Crane()), CRANEBENCH_OK);
    EXPECT_EQ(StepUntil(0.4, &run), CRANEBENCH_OK);
  }
  LawRun segfault(*law, Gains(2.0));
  ASSERT_EQ(segfault.Init(Crane()), CRANEBENCH_OK);
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
  // The sanitizer's own SEGV handler reports the fault and exits.
  EXPECT_DEATH(StepUntil(0.5, &segfault), "SEGV");
#else
  EXPECT_EXIT(StepUntil(0.5, &segfault), testing::KilledBySignal(SIGSEGV), "");
#endif
  LawRun aborts(*law, Gains(3.0));
  ASSERT_EQ(aborts.Init(Crane()), CRANEBENCH_OK);
  EXPECT_EXIT(StepUntil(0.5, &aborts), testing::KilledBySignal(SIGABRT), "");
}

TEST(Broken, LoopsForeverFromAtS) {
  const cranebench_law* law = Broken();
  ASSERT_NE(law, nullptr);
  LawRun run(*law, Gains(4.0));
  ASSERT_EQ(run.Init(Crane()), CRANEBENCH_OK);
  EXPECT_EQ(StepUntil(0.4, &run), CRANEBENCH_OK);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    StepUntil(0.5, &run);
    _exit(0);  // not reached
  }
  sleep(1);
  int status = 0;
  EXPECT_EQ(waitpid(child, &status, WNOHANG), 0) << "the endless loop ended";
  kill(child, SIGKILL);
  ASSERT_EQ(waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
}

}  // namespace
}  // namespace cranebench::law_test
