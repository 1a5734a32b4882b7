// The CI regression gate through the real binary: the committed baseline passes on an unchanged
// build, a deliberately changed gain is caught, malformed input is exit 2.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <utility>

#include <nlohmann/json.hpp>

#include "support/binary.hpp"
#include "support/output_files.hpp"
#include "support/scratch_dir.hpp"

namespace {

using cranebench::test_support::CliResult;
using cranebench::test_support::RunCranebench;

class CheckGate : public cranebench::test_support::ScratchTest {
 protected:
  // Runs the CI scenario set (results/ci-scenarios) with extra run arguments into dir_/out.
  void RunCiSet(const std::string& extra) {
    const std::string source = CRANEBENCH_SOURCE_DIR;
    const CliResult r =
        RunCranebench("run " + source + "/results/ci-scenarios --jobs 2 --trace-every 0 -q --out " +
                          (dir_ / "out").string() + " " + extra,
                      dir_);
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  CliResult Check(const std::string& baseline) {
    return RunCranebench(
        "check " + (dir_ / "out" / "metrics.json").string() + " --baseline " + baseline, dir_);
  }
  CliResult CheckAgainstTheCommittedBaseline() {
    return Check(std::string(CRANEBENCH_SOURCE_DIR) + "/results/baseline.json");
  }
};

TEST_F(CheckGate, CommittedBaselinePassesOnThisBuild) {
  RunCiSet("");
  const CliResult r = CheckAgainstTheCommittedBaseline();
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("15 runs"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(": 0 regressions"), std::string::npos) << r.out;
}

TEST_F(CheckGate, ADeliberatelyChangedGainIsCaught) {
  // λ11 220 → 200: a 9 % change of one surface gain.
  RunCiSet("--set /gain_overrides/lambda1=[200,150]");
  const CliResult r = CheckAgainstTheCommittedBaseline();
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.out.find("REGRESSION"), std::string::npos) << r.out;
  // The SMC's tracking error moves far beyond the default 0.1 % tolerance.
  EXPECT_NE(r.out.find("ngo-hong-smc"), std::string::npos) << r.out;
}

TEST_F(CheckGate, MalformedBaselineIsExit2WithFileAndPointer) {
  RunCiSet("--controllers passive --set /simulation/duration_s=1");
  const std::string bad =
      Write("bad.json", R"({"runs": [{"scenario": "x", "controller": 3, "gains": "g"}]})");
  const CliResult r = Check(bad);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(bad + ":/runs/0/controller: expected a string"), std::string::npos) << r.err;
  Write("bad.json", "{ not json");
  const CliResult r2 = Check(bad);
  EXPECT_EQ(r2.exit_code, 2);
  EXPECT_NE(r2.err.find("malformed JSON at line 1"), std::string::npos) << r2.err;
}

TEST_F(CheckGate, NullVersusValueIsARegressionBothWays) {
  RunCiSet("--controllers ngo-hong-smc --set /simulation/duration_s=1");
  // A baseline that says the run reduced the swing at 0.5 s where it never did, and the reverse.
  const std::string base =
      Write("base.json", R"({"runs": [{"scenario": "c1-waves-20s", "controller": "ngo-hong-smc",
      "gains": "paper-saturated", "status": "ok", "metrics": {"w0.t_red_0.02rad_s": 0.5}}]})");
  const CliResult r = Check(base);
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("never"), std::string::npos) << r.out;
}

// `check --update` writes into a new baseline the tolerance `check` applies to a baseline that
// names none (|a − b| ≤ 1e-9 + 1e-3·|b|): a value 0.05 % off passes, 0.2 % off is a regression.
TEST_F(CheckGate, UpdateWritesTheDefaultToleranceCheckApplies) {
  RunCiSet("--controllers ngo-hong-smc --set /simulation/duration_s=1");
  const std::string fresh = (dir_ / "fresh.json").string();
  ASSERT_EQ(RunCranebench("check " + (dir_ / "out" / "metrics.json").string() + " --baseline " +
                              fresh + " --update",
                          dir_)
                .exit_code,
            0);
  const nlohmann::json written = nlohmann::json::parse(cranebench::test_support::ReadText(fresh));
  EXPECT_EQ(written.at("tolerances"),
            nlohmann::json::parse(R"({"default": {"abs": 1e-9, "rel": 1e-3}, "rules": []})"));
  EXPECT_EQ(written.at("description"), "cranebench regression baseline");
  for (const auto& [factor, exit_code] : {std::pair{1.0005, 0}, std::pair{1.002, 1}}) {
    SCOPED_TRACE(factor);
    nlohmann::json baseline = written;
    baseline.erase("tolerances");
    for (auto& run : baseline.at("runs")) {
      for (auto& [name, value] : run.at("metrics").items()) {
        if (value.is_number() && value.get<double>() != 0.0) value = value.get<double>() * factor;
      }
    }
    const CliResult r = Check(Write("scaled.json", baseline.dump()));
    EXPECT_EQ(r.exit_code, exit_code) << r.out << r.err;
  }
}

}  // namespace
