// RunBatch under faults (issue 8): a run that throws, diverges or hits a solver error is recorded
// with its status and reason and the other runs finish, identically for any number of jobs; at
// most 2 × jobs runs are in flight, so memory does not grow with the number of runs; a batch
// whose in-flight runs would not fit the memory limit is refused before anything is written.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "harness/batch/batch.hpp"
#include "support/batch_runs.hpp"
#include "support/output_files.hpp"
#include "support/scratch_dir.hpp"

namespace cranebench {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using test_support::ReadRunTraces;
using test_support::ShippedAs;
using test_support::WithoutTiming;

class BatchFaults : public test_support::ScratchTest {};

// Three kinds of failure in one batch of six runs, each beside a run that succeeds.
std::vector<Scenario> MixedScenarios() {
  const std::string one_second = "/simulation/duration_s=1";
  return {
      // A 1 km crane on the rolling ship: the controlled payload swings beyond ±1.45 rad.
      ShippedAs("c1-waves", "tall-crane", {one_second, "/plant/crane_height_m=1e3"}),
      // A 1e-300 m rope: M⁻¹ overflows and CVODE's first right-hand side fails, for both laws.
      ShippedAs("c1-waves", "zero-rope", {one_second, "/plant/rope_length_m=1e-300"}),
      // Healthy; the test hook throws inside its ngo-hong-smc run at t = 0.5 s.
      ShippedAs("c1-waves", "throws", {one_second}),
  };
}

BatchSettings MixedSettings(const fs::path& out, unsigned jobs) {
  BatchSettings s;
  s.controllers = {ControlLaw::kPassive, ControlLaw::kNgoHongSmc};
  s.jobs = jobs;
  s.out_dir = out;
  s.trace_every = 10;
  s.sample_hook_for_tests = [](const std::string& scenario, ControlLaw law, double t) {
    if (scenario == "throws" && law == ControlLaw::kNgoHongSmc && t >= 0.5 - 1e-9) {
      throw std::runtime_error("injected fault at t = 0.5 s");
    }
  };
  return s;
}

TEST_F(BatchFaults, ThrowingDivergingAndSolverFailingRunsAreIsolated) {
  const std::vector<Scenario> scenarios = MixedScenarios();
  const BatchResult r = RunBatch(scenarios, MixedSettings(dir_ / "jobs1", 1));
  ASSERT_EQ(r.runs.size(), 6u);
  EXPECT_FALSE(r.interrupted);
  EXPECT_FALSE(r.all_ok());
  struct Expected {
    std::string scenario, controller;
    RunStatus status;
    std::string reason_prefix;
  };
  const std::vector<Expected> expected = {
      {"tall-crane", "passive", RunStatus::kOk, ""},
      {"tall-crane", "ngo-hong-smc", RunStatus::kFailed,
       "swing angle beyond 1.45 rad (divergence)"},
      {"zero-rope", "passive", RunStatus::kFailed,
       "solver: CVODE failed at t = 0: CV_FIRST_RHSFUNC_ERR"},
      {"zero-rope", "ngo-hong-smc", RunStatus::kFailed,
       "solver: CVODE failed at t = 0: CV_FIRST_RHSFUNC_ERR"},
      {"throws", "passive", RunStatus::kOk, ""},
      {"throws", "ngo-hong-smc", RunStatus::kFailed, "internal error: injected fault at t = 0.5 s"},
  };
  for (std::size_t i = 0; i < expected.size(); ++i) {
    SCOPED_TRACE(expected[i].scenario + "/" + expected[i].controller);
    EXPECT_EQ(r.runs[i].scenario, expected[i].scenario);
    EXPECT_EQ(r.runs[i].controller, expected[i].controller);
    EXPECT_EQ(r.runs[i].outcome.status, expected[i].status);
    EXPECT_EQ(r.runs[i].outcome.reason.rfind(expected[i].reason_prefix, 0), 0u)
        << r.runs[i].outcome.reason;
    if (expected[i].status == RunStatus::kOk) {
      EXPECT_EQ(r.runs[i].outcome.samples, 1001);
    }
  }
  // The thrown run keeps what it recorded before the exception: samples 0..499, failing in the
  // sample at t = 0.5 s (the 501st).
  const RunOutcome& thrown = r.runs[5].outcome;
  EXPECT_EQ(thrown.samples, 500);
  EXPECT_NEAR(thrown.failure_time_s, 0.5, 1e-12);  // 500 × 1 ms, up to rounding of k·T_s
  ASSERT_FALSE(r.runs[5].metrics.windows.empty());
  EXPECT_TRUE(r.runs[5].metrics.windows[0].peak_swing_rad.has_value());

  // Every output holds all six runs with their status and reason.
  const json metrics = json::parse(test_support::ReadText(r.metrics_json));
  ASSERT_EQ(metrics["runs"].size(), 6u);
  EXPECT_EQ(metrics["runs"][5]["status"], "failed");
  EXPECT_EQ(metrics["runs"][5]["reason"], "internal error: injected fault at t = 0.5 s");
  EXPECT_EQ(metrics["runs"][5]["samples"], 500);
  EXPECT_TRUE(fs::is_regular_file(r.traces_file));

  // Two jobs: the same outcomes and the same bytes (wall times aside).
  const BatchResult r2 = RunBatch(scenarios, MixedSettings(dir_ / "jobs2", 2));
  EXPECT_EQ(WithoutTiming(json::parse(test_support::ReadText(r2.metrics_json))),
            WithoutTiming(metrics));
  EXPECT_EQ(test_support::ReadText(r2.metrics_csv).size(),
            test_support::ReadText(r.metrics_csv).size());
}

TEST_F(BatchFaults, ARunThrowingAtItsFirstSampleFailsAloneEvenWhenAllDo) {
  BatchSettings s;
  s.controllers = {ControlLaw::kPassive, ControlLaw::kNgoHongSmc, ControlLaw::kProposedAsmc};
  s.jobs = 2;
  s.out_dir = dir_ / "out";
  s.sample_hook_for_tests = [](const std::string&, ControlLaw, double) {
    throw std::bad_alloc();  // what a run can really throw
  };
  const BatchResult r = RunBatch({ShippedAs("c1-waves", "c1", {"/simulation/duration_s=0.1"})}, s);
  ASSERT_EQ(r.runs.size(), 3u);
  for (const RunSummary& run : r.runs) {
    SCOPED_TRACE(run.controller);
    EXPECT_EQ(run.outcome.status, RunStatus::kFailed);
    EXPECT_EQ(run.outcome.reason, "internal error: std::bad_alloc");
    EXPECT_EQ(run.outcome.samples, 0);
    EXPECT_EQ(run.outcome.failure_time_s, 0.0);
  }
  EXPECT_TRUE(fs::is_regular_file(r.traces_file));
  EXPECT_TRUE(fs::is_regular_file(r.metrics_json));
}

// While run 0 is held, the other worker may start runs 1, 2, 3 only (window 2 × 2 jobs); without
// the window it would start all 11. Run 0 waits until the 12 runs started or 2 s passed, so the
// test cannot pass by the other worker being slow: with the window it waits the 2 s.
TEST_F(BatchFaults, AtMostTwiceJobsRunsAreInFlight) {
  std::vector<Scenario> scenarios;
  for (int i = 0; i < 6; ++i) {
    scenarios.push_back(
        ShippedAs("c1-waves", "s" + std::to_string(i), {"/simulation/duration_s=0.1"}));
  }
  std::mutex mutex;
  std::vector<std::pair<std::string, std::size_t>> starts;  // run, runs written before it started
  std::atomic<std::size_t> written{0}, started{0};
  BatchSettings s;
  s.controllers = {ControlLaw::kPassive, ControlLaw::kNgoHongSmc};
  s.jobs = 2;
  s.trace_every = 0;
  s.write_traces_file = false;
  s.out_dir = dir_ / "out";
  s.sample_hook_for_tests = [&](const std::string& scenario, ControlLaw law, double t) {
    if (t != 0.0) return;
    const std::string run = scenario + "/" + std::string(ControlLawName(law));
    {
      std::lock_guard<std::mutex> lock(mutex);
      starts.emplace_back(run, written.load());
    }
    ++started;
    if (run == "s0/passive") {
      const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(2);
      while (started.load() < 12 && std::chrono::steady_clock::now() < until) {
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      }
    }
  };
  const BatchResult r = RunBatch(scenarios, s, [&](const BatchProgress& p) { written = p.done; });
  ASSERT_EQ(r.runs.size(), 12u);
  ASSERT_EQ(starts.size(), 12u);
  std::vector<std::string> order;
  for (const RunSummary& run : r.runs) order.push_back(run.scenario + "/" + run.controller);
  for (const auto& [run, written_before] : starts) {
    const auto index =
        static_cast<std::size_t>(std::find(order.begin(), order.end(), run) - order.begin());
    EXPECT_LT(index, written_before + 4)
        << run << " started with " << written_before << " runs written";
  }
}

// Runs of different lengths: within the in-flight window the run with the most samples starts
// first (one job makes the start order exact: window {0, 1}, then {2, 3}, then {4}), yet every
// output lists and holds the runs in task order, the same for 1 and 2 jobs.
TEST_F(BatchFaults, LongestRunsStartFirstAndOutputsStayInTaskOrder) {
  const std::vector<std::string> durations = {"0.2", "1", "0.5", "2", "0.3"};
  std::vector<Scenario> scenarios;
  for (std::size_t i = 0; i < durations.size(); ++i) {
    scenarios.push_back(
        ShippedAs("c1-waves", "d" + std::to_string(i), {"/simulation/duration_s=" + durations[i]}));
  }
  std::mutex mutex;
  std::vector<std::string> starts;
  BatchSettings s;
  s.controllers = {ControlLaw::kNgoHongSmc};
  s.trace_every = 10;
  s.sample_hook_for_tests = [&](const std::string& scenario, ControlLaw, double t) {
    if (t != 0.0) return;
    std::lock_guard<std::mutex> lock(mutex);
    starts.push_back(scenario);
  };
  std::vector<BatchResult> results;
  for (unsigned jobs : {1u, 2u}) {
    s.jobs = jobs;
    s.out_dir = dir_ / ("jobs" + std::to_string(jobs));
    std::vector<std::size_t> progress;
    results.push_back(
        RunBatch(scenarios, s, [&](const BatchProgress& p) { progress.push_back(p.done); }));
    const BatchResult& r = results.back();
    ASSERT_EQ(r.runs.size(), durations.size());
    for (std::size_t i = 0; i < durations.size(); ++i) {
      EXPECT_EQ(r.runs[i].scenario, "d" + std::to_string(i)) << "jobs " << jobs;
      EXPECT_EQ(progress[i], i + 1) << "jobs " << jobs;
    }
    const json metrics = json::parse(test_support::ReadText(r.metrics_json));
    for (std::size_t i = 0; i < durations.size(); ++i) {
      EXPECT_EQ(metrics["runs"][i]["scenario"], "d" + std::to_string(i)) << "jobs " << jobs;
    }
    if (jobs == 1) {
      EXPECT_EQ(starts, (std::vector<std::string>{"d1", "d0", "d3", "d2", "d4"}));
    }
    starts.clear();
  }
  EXPECT_EQ(WithoutTiming(json::parse(test_support::ReadText(results[0].metrics_json))),
            WithoutTiming(json::parse(test_support::ReadText(results[1].metrics_json))));
  EXPECT_EQ(test_support::ReadText(results[0].metrics_csv),
            test_support::ReadText(results[1].metrics_csv));
  for (std::size_t i = 0; i < durations.size(); ++i) {
    const std::string group = "/runs/d" + std::to_string(i) + "/ngo-hong-smc";
    const auto one = ReadRunTraces(results[0].traces_file, group);
    const auto two = ReadRunTraces(results[1].traces_file, group);
    ASSERT_EQ(one.size(), TraceDatasets().size()) << group;
    EXPECT_EQ(one.front().size(), results[0].runs[i].outcome.samples / 10 + 1) << group;
    for (std::size_t k = 0; k < one.size(); ++k) {
      ASSERT_EQ(one[k].size(), two[k].size()) << group << " " << TraceDatasets()[k].name;
      EXPECT_EQ(std::memcmp(one[k].data(), two[k].data(), one[k].size() * sizeof(double)), 0)
          << group << " " << TraceDatasets()[k].name;
    }
  }
}

TEST_F(BatchFaults, ABatchBeyondTheMemoryLimitIsRefusedBeforeAnyOutput) {
  // 27.8 h at 1 kHz (the loader's 1e8-sample cap) traced at the full rate: ~50 GiB per run.
  const Scenario day = ShippedAs("c1-waves", "day", {"/simulation/duration_s=1e5"});
  BatchSettings s;
  s.controllers = {ControlLaw::kNgoHongSmc};
  s.trace_every = 1;
  s.out_dir = dir_ / "out";
  try {
    RunBatch({day}, s);
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), day.file);
    EXPECT_EQ(e.pointer(), "/simulation/duration_s");
    EXPECT_EQ(e.reason(),
              "the runs in flight would hold about 49.9 GiB of samples in memory (1 run(s) at "
              "once, up to 100000001 samples each, traced every 1 sample(s)), above the limit of "
              "8.0 GiB: shorten the run, raise --trace-every (0 = no traces) or lower --jobs");
  }
  EXPECT_FALSE(fs::exists(dir_ / "out"));

  // The limit counts the runs in flight: 2 jobs hold 4 runs of 1 s (~2.1 MiB each at the full
  // rate), 1 job 2 of them.
  const Scenario second = ShippedAs("c1-waves", "second", {"/simulation/duration_s=1"});
  const std::size_t per_run = EstimatedRunBytes(1001, 1, false);
  s.controllers = {ControlLaw::kPassive, ControlLaw::kNgoHongSmc};
  s.memory_limit_bytes = 3 * per_run;
  std::vector<Scenario> two = {second,
                               ShippedAs("c1-waves", "third", {"/simulation/duration_s=1"})};
  s.jobs = 2;
  EXPECT_THROW(RunBatch(two, s), InputError);
  EXPECT_FALSE(fs::exists(dir_ / "out"));
  s.jobs = 1;
  const BatchResult r = RunBatch(two, s);
  EXPECT_EQ(r.runs.size(), 4u);
  EXPECT_TRUE(r.all_ok());
}

// What a run holds: 7 full-rate metric channels (9 for the adaptive laws), twice, and the
// decimated trace rows of all datasets (53 columns; rows reserved: samples / trace_every + 1).
TEST(BatchMemory, EstimateCountsTheMetricChannelsAndTheTraceRows) {
  EXPECT_EQ(EstimatedRunBytes(1001, 0, false), 8u * 2 * 7 * 1001);
  EXPECT_EQ(EstimatedRunBytes(1001, 0, true), 8u * 2 * 9 * 1001);
  EXPECT_EQ(EstimatedRunBytes(1001, 10, false), 8u * (2 * 7 * 1001 + 53 * 101));
  EXPECT_EQ(EstimatedRunBytes(1001, 1, true), 8u * (2 * 9 * 1001 + 53 * 1002));
}

}  // namespace
}  // namespace cranebench
