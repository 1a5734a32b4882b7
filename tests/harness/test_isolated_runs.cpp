// Runs isolated in worker processes (harness/batch/isolated_run.hpp, `--isolate`,
// `--run-timeout`): the outputs of an isolated batch are those of the batch in process, bit for
// bit; a run whose worker segfaults, aborts, exits, sends garbage or loops forever fails alone,
// with the signal or the timeout and its time in its reason, and every other run is what it is
// without it; the cancel flag stops an isolated batch as it stops one in process. The faults are
// injected by the sample hook, which runs inside the worker.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <ostream>
#include <regex>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/format.hpp"
#include "harness/batch/batch.hpp"
#include "harness/batch/isolated_run.hpp"
#include "harness/batch/sweep.hpp"
#include "support/batch_runs.hpp"
#include "support/output_files.hpp"
#include "support/sanitizers.hpp"
#include "support/scratch_dir.hpp"

namespace cranebench {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using test_support::ReadRunTraces;
using test_support::ReadText;
using test_support::ShippedAs;
using test_support::WithoutTiming;

using Hook = std::function<void(const std::string&, ControlLaw, double)>;

// Three scenarios of 1 s (one with an impact, so two metric windows) × two laws (one adaptive).
std::vector<Scenario> ThreeScenarios(const std::string& duration_s = "1") {
  const std::string duration = "/simulation/duration_s=" + duration_s;
  return {
      ShippedAs("c1-waves", "waves", {duration}),
      ShippedAs("c4-impact", "impact", {duration, "/disturbances/payload_pulses/0/start_s=0.5"}),
      ShippedAs("c2-uncertainty", "uncertain", {duration})};
}

BatchSettings Settings(const fs::path& out, unsigned jobs, bool isolate, Hook hook = nullptr) {
  BatchSettings s;
  s.controllers = {ControlLaw::kNgoHongSmc, ControlLaw::kProposedAsmc};
  s.jobs = jobs;
  s.out_dir = out;
  s.trace_every = 10;
  s.isolate = isolate;
  s.sample_hook_for_tests = std::move(hook);
  return s;
}

// metrics.json with every wall time written as 0: the rest is the file's bytes.
std::string WithoutWallTimes(const std::string& text) {
  static const std::regex wall(R"("wall_time_s": [^,}\n]+)");
  return std::regex_replace(text, wall, "\"wall_time_s\": 0");
}

void ExpectSameTraces(const fs::path& a, const fs::path& b, const std::string& group) {
  const auto one = ReadRunTraces(a, group);
  const auto two = ReadRunTraces(b, group);
  ASSERT_EQ(one.size(), TraceDatasets().size()) << group;
  ASSERT_EQ(two.size(), one.size()) << group;
  for (std::size_t k = 0; k < one.size(); ++k) {
    ASSERT_EQ(one[k].size(), two[k].size()) << group << " " << TraceDatasets()[k].name;
    EXPECT_EQ(std::memcmp(one[k].data(), two[k].data(), one[k].size() * sizeof(double)), 0)
        << group << " " << TraceDatasets()[k].name;
  }
}

class IsolatedRuns : public test_support::ScratchTest {
 protected:
  void SetUp() override { SKIP_FORKING_TEST_UNDER_ASAN(); }
};

TEST_F(IsolatedRuns, OutputsEqualTheBatchInProcessBitForBit) {
  const std::vector<Scenario> scenarios = ThreeScenarios();
  for (unsigned jobs : {1u, 2u}) {
    SCOPED_TRACE("jobs " + std::to_string(jobs));
    const std::string tag = std::to_string(jobs);
    const BatchResult plain = RunBatch(scenarios, Settings(dir_ / ("plain" + tag), jobs, false));
    const BatchResult isolated = RunBatch(scenarios, Settings(dir_ / ("iso" + tag), jobs, true));
    ASSERT_EQ(isolated.runs.size(), 6u);
    EXPECT_TRUE(plain.all_ok());
    EXPECT_TRUE(isolated.all_ok());
    EXPECT_EQ(ReadText(isolated.metrics_csv), ReadText(plain.metrics_csv));
    EXPECT_EQ(WithoutWallTimes(ReadText(isolated.metrics_json)),
              WithoutWallTimes(ReadText(plain.metrics_json)));
    for (const RunSummary& run : plain.runs) {
      ExpectSameTraces(plain.traces_file, isolated.traces_file,
                       "/runs/" + run.scenario + "/" + run.controller);
    }
    // What no file holds, bit for bit too: the solver's statistics, NaN local errors included.
    for (std::size_t i = 0; i < plain.runs.size(); ++i) {
      const SolverStats& a = plain.runs[i].outcome.solver;
      const SolverStats& b = isolated.runs[i].outcome.solver;
      EXPECT_EQ(std::memcmp(&a, &b, sizeof a), 0) << plain.runs[i].scenario;
    }
  }
}

// A worker fault injected in one run (impact / proposed-asmc at its first sample at or after
// t = 0.5 s), what its reason starts with, and --run-timeout.
struct Fault {
  std::string name;
  std::function<void()> act;  // in the worker, at the sample
  std::string reason;         // before the time: REASON + "<t> s" (+ suffix)
  std::string suffix;
  double run_timeout_s = 0.0;
};

std::vector<Fault> Faults() {
  return {
      {"segfault", [] { std::raise(SIGSEGV); },
       "worker process killed by signal 11 (SIGSEGV) at t = ", ""},
      {"abort", [] { std::abort(); }, "worker process killed by signal 6 (SIGABRT) at t = ", ""},
      {"fpe", [] { std::raise(SIGFPE); }, "worker process killed by signal 8 (SIGFPE) at t = ", ""},
      {"exit3", [] { ::_exit(3); }, "worker process exited with status 3 at t = ", ""},
      {"no-result", [] { ::_exit(0); }, "worker process sent no result at t = ", ""},
      // The worker's pipe is its descriptor 3 (isolated_run.hpp).
      {"garbage",
       [] {
         (void)!::write(3, "garbage!garbage!garbage!", 24);
         ::_exit(0);
       },
       "worker process sent a malformed result (no header) at t = ", ""},
      {"endless-loop",
       [] {
         for (volatile unsigned i = 0;; i = i + 1) {
         }
       },
       "run timed out after 0.5 s (at t = ", ") (--run-timeout)", 0.5},
  };
}

void PrintTo(const Fault& fault, std::ostream* os) {
  *os << fault.name;
}

class WorkerFaults : public test_support::ScratchTest, public ::testing::WithParamInterface<Fault> {
 protected:
  void SetUp() override { SKIP_FORKING_TEST_UNDER_ASAN(); }
};

TEST_P(WorkerFaults, FailOneRunAndLeaveTheOthersAsTheyAreWithoutIt) {
  const Fault& fault = GetParam();
  const std::vector<Scenario> scenarios = ThreeScenarios();
  const BatchResult plain = RunBatch(scenarios, Settings(dir_ / "plain", 2, false));
  for (unsigned jobs : {1u, 2u}) {
    SCOPED_TRACE("jobs " + std::to_string(jobs));
    const auto act = fault.act;
    BatchSettings s = Settings(
        dir_ / ("faulted" + std::to_string(jobs)), jobs, true,
        [act](const std::string& scenario, ControlLaw law, double t) {
          if (scenario == "impact" && law == ControlLaw::kProposedAsmc && t >= 0.5 - 1e-9) {
            act();
          }
        });
    s.run_timeout_s = fault.run_timeout_s;
    const BatchResult r = RunBatch(scenarios, s);
    ASSERT_EQ(r.runs.size(), 6u);
    EXPECT_FALSE(r.interrupted);
    EXPECT_TRUE(r.committed);
    const RunSummary& failed = r.runs[3];
    ASSERT_EQ(failed.scenario, "impact");
    ASSERT_EQ(failed.controller, "proposed-asmc");
    EXPECT_EQ(failed.outcome.status, RunStatus::kFailed);
    EXPECT_NEAR(failed.outcome.failure_time_s, 0.5, 1e-12);
    EXPECT_EQ(failed.outcome.reason,
              fault.reason + FormatNumber(failed.outcome.failure_time_s) + " s" + fault.suffix);
    EXPECT_EQ(failed.outcome.samples, 500);  // the sample at 0.5 s, the 501st, never recorded
    // Nothing it recorded survives the worker: its windows have no values, its traces no rows.
    ASSERT_EQ(failed.metrics.windows.size(), 2u);
    EXPECT_FALSE(failed.metrics.windows[0].peak_swing_rad.has_value());
    const auto traces = ReadRunTraces(r.traces_file, "/runs/impact/proposed-asmc");
    ASSERT_EQ(traces.size(), TraceDatasets().size());
    EXPECT_TRUE(traces.front().empty());

    const json metrics = json::parse(ReadText(r.metrics_json));
    const json expected = json::parse(ReadText(plain.metrics_json));
    ASSERT_EQ(metrics["runs"].size(), 6u);
    EXPECT_EQ(metrics["runs"][3]["status"], "failed");
    EXPECT_EQ(metrics["runs"][3]["reason"], failed.outcome.reason);
    for (std::size_t i = 0; i < 6; ++i) {
      if (i == 3) continue;
      SCOPED_TRACE(r.runs[i].scenario + "/" + r.runs[i].controller);
      EXPECT_EQ(r.runs[i].outcome.status, RunStatus::kOk);
      EXPECT_EQ(WithoutTiming(metrics["runs"][i]), WithoutTiming(expected["runs"][i]));
      ExpectSameTraces(plain.traces_file, r.traces_file,
                       "/runs/" + r.runs[i].scenario + "/" + r.runs[i].controller);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(IsolatedRuns, WorkerFaults, ::testing::ValuesIn(Faults()),
                         [](const auto& info) {
                           std::string name = info.param.name;
                           std::replace(name.begin(), name.end(), '-', '_');
                           return name;
                         });

// --run-timeout alone isolates (a loop inside a run cannot be stopped in a thread).
TEST_F(IsolatedRuns, ATimeoutAloneIsolatesTheRun) {
  BatchSettings s =
      Settings(dir_ / "out", 1, false, [](const std::string& scenario, ControlLaw, double) {
        if (scenario == "waves") std::raise(SIGSEGV);  // would end this test without isolation
      });
  s.controllers = {ControlLaw::kPassive};
  s.run_timeout_s = 60;
  const BatchResult r = RunBatch(ThreeScenarios(), s);
  ASSERT_EQ(r.runs.size(), 3u);
  EXPECT_EQ(r.runs[0].outcome.reason, "worker process killed by signal 11 (SIGSEGV) at t = 0 s");
  EXPECT_EQ(r.runs[0].outcome.samples, 0);
  EXPECT_EQ(r.runs[1].outcome.status, RunStatus::kOk);
  EXPECT_EQ(r.runs[2].outcome.status, RunStatus::kOk);
}

// An interrupted batch of three runs that kept the first: committed, ok, alone in the outputs.
void ExpectOnlyTheFirstRunKept(const BatchResult& r) {
  EXPECT_TRUE(r.interrupted);
  EXPECT_TRUE(r.committed);
  ASSERT_EQ(r.runs.size(), 1u);
  EXPECT_EQ(r.runs[0].scenario, "waves");
  EXPECT_EQ(r.runs[0].outcome.status, RunStatus::kOk);
  EXPECT_EQ(json::parse(ReadText(r.metrics_json))["runs"].size(), 1u);
}

// The cancel flag raised in the parent alone (`kill PID`): the worker of the run in flight, here
// stuck in a loop, is killed, the run is cancelled, and the batch keeps the runs before it.
std::atomic<bool> g_cancel{false};

TEST_F(IsolatedRuns, CancelInTheParentKillsTheWorkerAndKeepsThePrefix) {
  g_cancel = false;
  const fs::path marker = dir_ / "stuck";
  BatchSettings s =
      Settings(dir_ / "out", 1, true, [marker](const std::string& scenario, ControlLaw, double) {
        if (scenario != "impact") return;
        std::ofstream(marker) << "in the loop\n";
        for (volatile unsigned i = 0;; i = i + 1) {
        }
      });
  s.controllers = {ControlLaw::kPassive};
  s.cancel = &g_cancel;
  s.run_timeout_s = 120;  // only guards a hang: a run failed by it fails the test
  std::thread canceller([&] {
    while (!fs::exists(marker)) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    g_cancel = true;
  });
  const BatchResult r = RunBatch(ThreeScenarios(), s);
  canceller.join();
  ExpectOnlyTheFirstRunKept(r);
}

// Ctrl-C at a terminal reaches the whole process group: the worker's inherited handler raises its
// copy of the flag and its run stops as cancelled, as in process, and that run and the later ones
// are not kept; the parent's flag, when raised too, stops the batch. Both ways: the worker alone,
// and the worker and the parent.
extern "C" void RaiseCancel(int) {
  g_cancel = true;
}

TEST_F(IsolatedRuns, SigintToTheWorkerStopsTheBatchAsInProcess) {
  struct sigaction action {
  }, previous{};
  action.sa_handler = RaiseCancel;
  sigemptyset(&action.sa_mask);
  ASSERT_EQ(sigaction(SIGINT, &action, &previous), 0);
  for (const bool parent_too : {false, true}) {
    SCOPED_TRACE(parent_too ? "worker and parent" : "worker alone");
    g_cancel = false;
    BatchSettings s = Settings(dir_ / ("out" + std::to_string(parent_too)), 1, true,
                               [parent_too](const std::string& scenario, ControlLaw, double t) {
                                 if (scenario != "impact" || t != 0.0) return;
                                 if (parent_too) ::kill(::getppid(), SIGINT);
                                 std::raise(SIGINT);
                               });
    s.controllers = {ControlLaw::kPassive};
    s.cancel = &g_cancel;
    // Past the run's check of the flag at its 1000th sample.
    const BatchResult r = RunBatch(ThreeScenarios("2.5"), s);
    ExpectOnlyTheFirstRunKept(r);
  }
  sigaction(SIGINT, &previous, nullptr);
}

// A sweep's points run their runs through the same runner: isolated, the point files are those of
// the sweep in process (timing aside), and a crash fails its run only.
TEST_F(IsolatedRuns, SweepPointsAreTheSameIsolatedAndACrashFailsOneRun) {
  const std::string file = Write("sweep.json", R"({
    "base": "c1-waves", "set": ["/simulation/duration_s=0.5"],
    "controllers": ["passive", "ngo-hong-smc"],
    "axes": [{"name": "mass", "pointer": "/plant/payload_mass_kg", "values": [1.0, 1.5]}]
  })");
  const SweepDefinition sweep = LoadSweep(file);
  SweepSettings plain;
  plain.jobs = 2;
  plain.out_dir = dir_ / "plain";
  const SweepResult a = RunSweep(sweep, plain);
  SweepSettings isolated = plain;
  isolated.out_dir = dir_ / "isolated";
  isolated.isolate = true;
  const SweepResult b = RunSweep(sweep, isolated);
  EXPECT_EQ(WithoutTiming(json::parse(ReadText(b.outputs.metrics_json))),
            WithoutTiming(json::parse(ReadText(a.outputs.metrics_json))));
  EXPECT_EQ(a.outputs.failed_runs, 0u);

  SweepSettings crashing = isolated;
  crashing.out_dir = dir_ / "crashing";
  crashing.sample_hook_for_tests = [](const std::string&, ControlLaw law, double t) {
    if (law == ControlLaw::kNgoHongSmc && t >= 0.25 - 1e-9) std::abort();
  };
  const SweepResult c = RunSweep(sweep, crashing);
  EXPECT_EQ(c.outputs.failed_runs, 2u);
  const json runs = json::parse(ReadText(c.outputs.metrics_json))["runs"];
  ASSERT_EQ(runs.size(), 4u);
  for (const json& run : runs) {
    SCOPED_TRACE(run.dump());
    if (run["controller"] == "passive") {
      EXPECT_EQ(run["status"], "ok");
    } else {
      EXPECT_EQ(run["status"], "failed");
      EXPECT_EQ(run["reason"].get<std::string>().rfind(
                    "worker process killed by signal 6 (SIGABRT) at t = 0.25", 0),
                0u);
    }
  }
}

// The message itself: a round trip keeps every byte; any prefix is a truncated result, anything
// after it, another magic or an impossible count a malformed one, and none of them crashes.
TEST(IsolatedRunMessage, RoundTripsAndRefusesWhatIsNotAWholeMessage) {
  const Scenario sc =
      ShippedAs("c4-impact", "m",
                {"/simulation/duration_s=0.7", "/disturbances/payload_pulses/0/start_s=0.5"});
  const GainSet gains = LoadGainSet(sc);
  const Plant plant(sc.plant, sc.ship, sc.disturbances);
  RunnerSettings settings;
  settings.trace_every = 1;
  const FinishedRun run = SimulateRun({&sc, &gains, &plant, ControlLaw::kProposedAsmc}, settings);
  ASSERT_EQ(run.summary.outcome.status, RunStatus::kOk);
  const std::vector<unsigned char> message = EncodeFinishedRun(run);

  FinishedRun back;
  std::string error;
  ASSERT_TRUE(DecodeFinishedRun(message, &back, &error)) << error;
  EXPECT_EQ(EncodeFinishedRun(back), message);
  EXPECT_EQ(back.summary.metrics.windows.size(), 2u);
  ASSERT_EQ(back.trace.datasets.size(), run.trace.datasets.size());
  EXPECT_EQ(back.trace.datasets[0].chunks(), run.trace.datasets[0].chunks());

  const std::span<const unsigned char> bytes(message);
  for (std::size_t n = 0; n < message.size(); n += 1 + n / 8) {
    FinishedRun out;
    EXPECT_FALSE(DecodeFinishedRun(bytes.first(n), &out, &error)) << n;
    EXPECT_EQ(error, n == 0 ? "sent no result"
                            : "sent a truncated result (" + std::to_string(n) + " of " +
                                  (n < 16 ? "at least 16" : std::to_string(message.size())) +
                                  " bytes)");
  }
  std::vector<unsigned char> longer = message;
  longer.push_back(0);
  EXPECT_FALSE(DecodeFinishedRun(longer, &back, &error));
  EXPECT_EQ(error, "sent a malformed result (" + std::to_string(longer.size()) + " bytes, " +
                       std::to_string(message.size()) + " announced)");
  std::vector<unsigned char> other = message;
  other[0] ^= 0xff;
  EXPECT_FALSE(DecodeFinishedRun(other, &back, &error));
  EXPECT_EQ(error, "sent a malformed result (no header)");
  // The scenario name's size (the payload's first 8 bytes) beyond the message.
  std::vector<unsigned char> count = message;
  count[16 + 7] = 0x7f;
  EXPECT_FALSE(DecodeFinishedRun(count, &back, &error));
  EXPECT_EQ(error, "sent a malformed result (a count beyond its bytes)");
  // Every byte of the payload flipped in turn: decoded or refused, never a crash.
  for (std::size_t k = 16; k < std::min<std::size_t>(message.size(), 4096); ++k) {
    std::vector<unsigned char> flipped = message;
    flipped[k] ^= 0x5a;
    FinishedRun out;
    (void)DecodeFinishedRun(flipped, &out, &error);
  }
}

}  // namespace
}  // namespace cranebench
