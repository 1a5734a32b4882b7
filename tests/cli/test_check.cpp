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
  // Runs the CI scenario set (scenarios/ci/) with extra run arguments into dir_/out.
  void RunCiSet(const std::string& extra) {
    const std::string source = CRANEBENCH_SOURCE_DIR;
    const CliResult r =
        RunCranebench("run " + source + "/scenarios/ci/ --jobs 2 --trace-every 0 -q --out " +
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

// `check --update` reads its inputs by `check`'s rules: what `check` would refuse is refused
// before a baseline is written (exit 2, file:pointer: reason, the earlier baseline unchanged).
TEST_F(CheckGate, UpdateRefusesWhatCheckRefuses) {
  const std::string metrics = (dir_ / "metrics.json").string();
  const std::string baseline = (dir_ / "baseline.json").string();
  const auto update = [&](const std::string& metrics_text, const std::string& previous) {
    Write("metrics.json", metrics_text);
    std::filesystem::remove(baseline);
    if (!previous.empty()) Write("baseline.json", previous);
    const CliResult r =
        RunCranebench("check " + metrics + " --baseline " + baseline + " --update", dir_);
    EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
    if (previous.empty()) {
      EXPECT_FALSE(std::filesystem::exists(baseline));
    } else {
      EXPECT_EQ(cranebench::test_support::ReadText(baseline), previous);
    }
    return r.err;
  };
  const std::string run =
      R"({"scenario": "s", "controller": "c", "gains": "g", "status": "ok", "metrics": {"m": 1}})";
  const std::string good = R"({"runs": [)" + run + "]}";
  EXPECT_EQ(update(R"({"runs": [)" + run + "," + run + "]}", ""),
            "cranebench: error: " + metrics +
                ":/runs/1: run 's/c/g' appears twice (also at /runs/0): one of them would hide "
                "the other\n");
  EXPECT_EQ(update(R"({"runs": []})", ""),
            "cranebench: error: " + metrics +
                ":/runs: holds no runs: a baseline of it would check nothing\n");
  EXPECT_EQ(update(R"({"runs": [{"scenario": "s", "controller": "c", "status": "ok",
                                 "metrics": {}}]})",
                   ""),
            "cranebench: error: " + metrics + ":/runs/0: missing required key 'gains'\n");
  EXPECT_EQ(update(R"({"runs": [{"scenario": "s", "controller": "c", "gains": "g",
                                 "status": "ok", "metrics": {"m": "1"}}]})",
                   ""),
            "cranebench: error: " + metrics +
                ":/runs/0/metrics/m: expected a number or null, got string\n");
  EXPECT_EQ(update(good, R"({"tolerances": {"default": {"abs": -1, "rel": 0}}, "runs": []})"),
            "cranebench: error: " + baseline + ":/tolerances/default/abs: must be a number >= 0\n");
  EXPECT_EQ(update(good, R"({"description": 3, "runs": []})"),
            "cranebench: error: " + baseline + ":/description: expected a string, got number\n");
  EXPECT_EQ(update(good, R"({"command": ["x"], "runs": []})"),
            "cranebench: error: " + baseline + ":/command: expected a string, got array\n");

  // What it writes, `check` accepts.
  Write("metrics.json", good);
  std::filesystem::remove(baseline);
  ASSERT_EQ(
      RunCranebench("check " + metrics + " --baseline " + baseline + " --update", dir_).exit_code,
      0);
  const CliResult r = RunCranebench("check " + metrics + " --baseline " + baseline, dir_);
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
}
