// `--isolate` and `--run-timeout SECONDS` through the real binary (harness/batch/isolated_run.hpp;
// the faults a worker can have are injected in tests/harness/test_isolated_runs.cpp, which reaches
// the sample hook): the outputs of an isolated run equal those in process, a run past its timeout
// fails alone with exit 1, and a bad timeout is a usage error, exit 2, with nothing written.
// SIGINT, SIGTERM and SIGHUP on an isolated batch: tests/cli/test_faults.cpp (Interrupt).
#include <gtest/gtest.h>

#include <regex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "support/binary.hpp"
#include "support/output_files.hpp"
#include "support/sanitizers.hpp"
#include "support/scratch_dir.hpp"

namespace {

namespace fs = std::filesystem;
namespace test_support = cranebench::test_support;
using nlohmann::json;
using test_support::CliResult;
using test_support::ReadText;
using test_support::TreeNames;
using test_support::WithoutTiming;

class IsolateCli : public test_support::ScratchTest {
 protected:
  CliResult Run(const std::string& args) {
    return test_support::RunCranebench(args, dir_ / "capture", dir_ / "work");
  }
  void SetUp() override {
    SKIP_FORKING_TEST_UNDER_ASAN();
    fs::create_directories(dir_ / "work");
  }
};

TEST_F(IsolateCli, AnIsolatedRunWritesWhatTheRunInProcessWrites) {
  const std::string args =
      "run c1-waves c4-impact --controllers passive,proposed-asmc --set /simulation/duration_s=1 "
      "--jobs 2 -q --out ";
  const CliResult plain = Run(args + "plain");
  const CliResult isolated = Run(args + "isolated --isolate");
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  ASSERT_EQ(isolated.exit_code, 0) << isolated.err;
  EXPECT_EQ(isolated.err, "");
  EXPECT_EQ(ReadText(dir_ / "work" / "isolated" / "metrics.csv"),
            ReadText(dir_ / "work" / "plain" / "metrics.csv"));
  EXPECT_EQ(WithoutTiming(json::parse(ReadText(dir_ / "work" / "isolated" / "metrics.json"))),
            WithoutTiming(json::parse(ReadText(dir_ / "work" / "plain" / "metrics.json"))));
  EXPECT_EQ(TreeNames(dir_ / "work" / "isolated"),
            (std::vector<std::string>{"metrics.csv", "metrics.json", "traces.h5"}));
}

// A run of 300 s on RK4 with 50 steps per sample (~10 s of CPU here) beside one of 0.2 s: the long
// one is killed at 1 s and failed, the short one is kept, exit 1. --run-timeout alone isolates.
TEST_F(IsolateCli, ARunPastItsTimeoutFailsAloneAndExitsOne) {
  Write("work/long.json", R"({"extends": "c1-waves", "simulation": {"duration_s": 300,
    "integrator": {"method": "rk4", "rk4_substeps": 50}}})");
  Write("work/short.json", R"({"extends": "c1-waves", "simulation": {"duration_s": 0.2}})");
  const CliResult r =
      Run("run long.json short.json --controllers ngo-hong-smc --trace-every 0 -q --run-timeout 1 "
          "--out out");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  const json runs = json::parse(ReadText(dir_ / "work" / "out" / "metrics.json"))["runs"];
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0]["scenario"], "long");
  EXPECT_EQ(runs[0]["status"], "failed");
  const std::string reason = runs[0]["reason"];
  EXPECT_TRUE(std::regex_match(
      reason, std::regex(R"(run timed out after 1 s \(at t = [0-9.e+-]+ s\) \(--run-timeout\))")))
      << reason;
  EXPECT_GT(runs[0]["failure_time_s"].get<double>(), 0.0);
  EXPECT_LT(runs[0]["samples"].get<long>(), 300001);
  EXPECT_EQ(runs[1]["scenario"], "short");
  EXPECT_EQ(runs[1]["status"], "ok");
  EXPECT_EQ(runs[1]["samples"], 201);
  EXPECT_NE(r.out.find("run timed out after 1 s"), std::string::npos) << r.out;
}

TEST_F(IsolateCli, ABadRunTimeoutIsAUsageErrorAndWritesNothing) {
  for (const std::string command : {"run c1-waves", "sweep s.json", "tune t.json"}) {
    for (const std::string value : {"0", "-1", "-0", "nan", "inf", "1e999", "abc", "5s", "''"}) {
      SCOPED_TRACE(command + " --run-timeout " + value);
      const CliResult r = Run(command + " --run-timeout " + value + " --out out");
      EXPECT_EQ(r.exit_code, 2);
      const std::string shown = value == "''" ? "" : value;
      EXPECT_EQ(
          r.err.rfind(
              "--run-timeout: must be a finite number of seconds > 0, got '" + shown + "'\n", 0),
          0u)
          << r.err;
      EXPECT_EQ(TreeNames(dir_ / "work"), std::vector<std::string>{});  // no out/
    }
  }
  const CliResult missing = Run("run c1-waves --run-timeout");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("--run-timeout"), std::string::npos) << missing.err;
}

TEST_F(IsolateCli, HelpNamesTheFlagsOfRunSweepAndTune) {
  for (const std::string command : {"run", "sweep", "tune"}) {
    const CliResult r = Run(command + " --help");
    EXPECT_EQ(r.exit_code, 0);
    EXPECT_NE(r.out.find("--isolate"), std::string::npos) << command;
    EXPECT_NE(r.out.find("--run-timeout SECONDS"), std::string::npos) << command;
  }
}

}  // namespace
