// `cranebench tune` through the real binary: SIGINT keeps the log (every line parses) and writes
// the best gain set so far, exit 130, and `run --gains` takes that file; every kind of bad tune
// file is exit 2 with one line naming the file, the JSON pointer and the reason.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "support/binary.hpp"
#include "support/output_files.hpp"
#include "support/scratch_dir.hpp"

namespace {

namespace fs = std::filesystem;
namespace test_support = cranebench::test_support;
using nlohmann::json;
using test_support::CliResult;
using test_support::kCranebench;
using test_support::Quote;
using test_support::ReadText;

class TuneCli : public test_support::ScratchTest {
 protected:
  CliResult Run(const std::string& args) { return test_support::RunCranebench(args, dir_); }
};

std::size_t Lines(const std::string& text) {
  std::size_t n = 0;
  for (char c : text) n += c == '\n';
  return n;
}

TEST_F(TuneCli, SigintKeepsTheLogWritesTheBestSoFarAndExits130) {
  // 2000 evaluations of two 10 s runs: minutes of work, so the signal always lands mid-tune.
  const std::string tune = Write("long.json", R"({
    "law": "ngo-hong-smc", "training": ["c3-initial-swing", "c1-waves"], "gains": "retuned",
    "set": ["/simulation/duration_s=10"],
    "keys": {"k_smc_N": {"min": 1, "max": 400, "scale": "log", "axes": "tied", "start": 80}},
    "budget": {"evaluations": 2000}})");
  const std::string out = Path("out");
  const pid_t pid = test_support::Spawn({kCranebench, "tune", tune, "--jobs", "1", "--out", out},
                                        Path("stdout"), Path("stderr"));
  ASSERT_GT(pid, 0);
  const fs::path log = fs::path(out) / "tune-log.jsonl";
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (Lines(ReadText(log)) < 4 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
  const std::string err = ReadText(dir_ / "stderr");
  EXPECT_EQ(WEXITSTATUS(status), 130) << err;
  EXPECT_NE(err.find("cranebench: interrupted: "), std::string::npos) << err;
  EXPECT_NE(err.find("; the same command resumes"), std::string::npos) << err;

  // Every line of the log is whole JSON: the header, then evaluations 1, 2, ... in order.
  std::istringstream lines(ReadText(log));
  std::string line;
  std::size_t n = 0;
  while (std::getline(lines, line)) {
    const json j = json::parse(line);
    if (n > 0) {
      EXPECT_EQ(j.at("evaluation").get<std::size_t>(), n);
    }
    ++n;
  }
  EXPECT_GE(n, 4u);
  EXPECT_LT(n, 2001u);
  const json summary = json::parse(ReadText(fs::path(out) / "tune.json"));
  EXPECT_EQ(summary.at("stopped_by"), "interrupted");
  EXPECT_FALSE(summary.at("complete").get<bool>());
  EXPECT_EQ(summary.at("evaluations").get<std::size_t>(), n - 1);
  for (const auto& e : fs::directory_iterator(out)) {
    EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
  }
  // The best so far is a gain set `run` takes.
  const CliResult run =
      Run("run c3-initial-swing --controllers ngo-hong-smc --trace-every 0 -q "
          "--set /simulation/duration_s=1 --gains " +
          Quote(out + "/best-gains.json") + " --out " + Quote(Path("run")));
  EXPECT_EQ(run.exit_code, 0) << run.out << run.err;
}

TEST_F(TuneCli, ChecksAFileWithoutRunningAndNamesTheIntegrator) {
  const std::string tune = Write("ok.json", R"({
    "law": "zhu-khayati-asmc", "training": ["c1-waves"], "gains": "retuned",
    "keys": {"alpha": {"min": 0.1, "max": 100, "scale": "log"}}})");
  const CliResult r = Run("tune " + Quote(tune) + " --check --out " + Quote(Path("out")));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("  alpha in [0.1, 100] log, start 3\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("integrator: {\"absolute_tolerance\":1e-08,\"method\":\"erk\""),
            std::string::npos)
      << r.out;
  EXPECT_FALSE(fs::exists(Path("out")));
}

// A sweep file as the training set: each point is a training run (here 2 masses × 2 ropes), and a
// sweep that sets its own gains is refused, since the training runs the tuned gain set.
TEST_F(TuneCli, SweepPointsAreTheTrainingRuns) {
  Write("train.json", R"({
    "base": "c3-initial-swing", "controllers": ["ngo-hong-smc"],
    "set": ["/simulation/duration_s=1"],
    "axes": [{"name": "m", "pointer": "/plant/payload_mass_kg", "values": [0.5, 1]},
             {"name": "l", "pointer": "/plant/rope_length_m", "values": [0.3, 0.5]}]})");
  const std::string tune = Write("t.json", R"({
    "law": "ngo-hong-smc", "training": {"sweep": "train.json"}, "gains": "retuned",
    "keys": {"k_smc_N": {"min": 1, "max": 400, "scale": "log", "axes": "tied", "start": 80}},
    "budget": {"evaluations": 3}})");
  const CliResult check = Run("tune " + Quote(tune) + " --check");
  ASSERT_EQ(check.exit_code, 0) << check.err;
  EXPECT_NE(check.out.find("4 training run(s)"), std::string::npos) << check.out;
  const CliResult r = Run("tune " + Quote(tune) + " --jobs 2 --quiet --out " + Quote(Path("out")));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json summary = json::parse(ReadText(dir_ / "out" / "tune.json"));
  EXPECT_NE(summary.dump().find("c3-initial-swing.p0003"), std::string::npos) << summary.dump(2);

  Write("train.json", R"({"base": "c3-initial-swing", "gains": "paper",
    "axes": [{"name": "m", "pointer": "/plant/payload_mass_kg", "values": [0.5, 1]}]})");
  const CliResult refused = Run("tune " + Quote(tune) + " --check");
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.err.find(tune + ":/training/sweep: the sweep '"), std::string::npos)
      << refused.err;
  EXPECT_NE(refused.err.find("sets \"gains\" ('paper'): a training sweep runs the tuned gain set"),
            std::string::npos)
      << refused.err;
}

struct BadTune {
  const char* name;
  const char* text;     // the tune file
  const char* pointer;  // of the error
  const char* reason;   // the whole reason
};

// Valid but for one thing each (base: SMC, one tied key, the first condition).
const std::vector<BadTune> kBadTunes = {
    {"unknown-top-key",
     R"({"law": "ngo-hong-smc", "training": "c1-waves", "budjet": {},
         "keys": {"k_smc_N": {"min": 1, "max": 400}}})",
     "/budjet", "unknown key 'budjet' (did you mean 'budget'?)"},
    {"unknown-law",
     R"({"law": "ngo-hong", "training": "c1-waves", "keys": {"k_smc_N": {"min": 1, "max": 400}}})",
     "/law",
     "expected one of 'proposed-asmc', 'zhu-khayati-asmc', 'ngo-hong-smc', got 'ngo-hong' (did "
     "you mean 'ngo-hong-smc'?)"},
    {"passive",
     R"({"law": "passive", "training": "c1-waves", "keys": {"k_smc_N": {"min": 1, "max": 400}}})",
     "/law", "the passive crane has no gains to tune"},
    {"unknown-gain",
     R"({"law": "ngo-hong-smc", "training": "c1-waves", "keys": {"k_smc": {"min": 1, "max": 4}}})",
     "/keys/k_smc",
     "unknown gain-set key 'k_smc' (tunable: 'lambda1', 'lambda2', 'lambda3', 'k_smc_N', "
     "'boundary_layer', 'k_star_initial_N', 'alpha', 'beta_N', 'epsilon_factor', 'k_star_min_N', "
     "'exp_sigma_cap', 'kappa') (did you mean 'k_smc_N'?)"},
    {"not-this-law",
     R"({"law": "ngo-hong-smc", "training": "c1-waves", "keys": {"alpha": {"min": 1, "max": 4}}})",
     "/keys/alpha",
     "'alpha' is not a gain of ngo-hong-smc (its keys: lambda1, lambda2, lambda3, k_smc_N, "
     "boundary_layer)"},
    {"actuator-key",
     R"({"law": "ngo-hong-smc", "training": "c1-waves",
         "keys": {"force_limit_N": {"min": 1, "max": 4}}})",
     "/keys/force_limit_N",
     "'force_limit_N' is the actuator's limit, the same for every law: not a gain to tune (set "
     "it in the starting gain set)"},
    {"bound-outside-the-gain",
     R"({"law": "zhu-khayati-asmc", "training": "c1-waves", "keys": {"alpha": {"min": 0, "max": 4}}})",
     "/keys/alpha/min", "'alpha' = 0 is refused by the gain set: alpha: must be > 0, got 0"},
    {"empty-bounds",
     R"({"law": "zhu-khayati-asmc", "training": "c1-waves", "keys": {"alpha": {"min": 2, "max": 2}}})",
     "/keys/alpha/max", "must be > min (2): the bounds of 'alpha' are empty, got 2"},
    {"inverted-bounds",
     R"({"law": "ngo-hong-smc", "training": "c1-waves",
         "keys": {"k_smc_N": {"min": [1, 500], "max": [400, 400]}}})",
     "/keys/k_smc_N/max/1", "must be > min (500): the bounds of 'k_smc_N/1' are empty, got 400"},
    {"log-non-positive",
     R"({"law": "ngo-hong-smc", "training": "c1-waves",
         "keys": {"lambda2": {"min": -1, "max": 1, "scale": "log", "axes": "x", "start": 0.1}}})",
     "/keys/lambda2/min",
     "a log scale needs min > 0, got -1 (use \"scale\": \"linear\" for bounds that reach 0 or "
     "below)"},
    {"start-outside",
     R"({"law": "zhu-khayati-asmc", "training": "c1-waves", "gains": "retuned",
         "keys": {"alpha": {"min": 5, "max": 10}}})",
     "/keys/alpha",
     "the start of 'alpha' (3, from the starting gain set 'retuned') is outside its bounds [5, "
     "10]: give 'start' or widen the bounds"},
    {"cross-field-corner",
     R"({"law": "ngo-hong-smc", "training": "c1-waves", "gains": "retuned",
         "keys": {"lambda2": {"min": 0.01, "max": 1, "axes": "x"},
                  "lambda3": {"min": -1, "max": 5, "axes": "x", "start": 2}}})",
     "/keys/lambda3/min",
     "'lambda3/0' = -1 is refused by the gain set: lambda3/0: must have the sign of lambda2/0 "
     "(condition (14)), got -1"},
    {"unknown-algorithm",
     R"({"law": "ngo-hong-smc", "training": "c1-waves",
         "keys": {"k_smc_N": {"min": 1, "max": 400}},
         "search": {"local": {"algorithm": "LN_BOBYQ"}}})",
     "/search/local/algorithm",
     "expected one of 'LN_BOBYQA', 'LN_SBPLX', 'LN_NELDERMEAD', 'LN_COBYLA', got 'LN_BOBYQ' (did "
     "you mean 'LN_BOBYQA'?)"},
    {"global-beyond-budget",
     R"({"law": "ngo-hong-smc", "training": "c1-waves",
         "keys": {"k_smc_N": {"min": 1, "max": 400}},
         "search": {"global": {"evaluations": 50}}, "budget": {"evaluations": 50}})",
     "/search/global/evaluations",
     "must be in [0, 49] (the budget less the start point's evaluation), got 50"},
    // NLopt's BOBYQA would fail after the global stage ("insufficient space between the bounds").
    {"bobyqa-step-beyond-half",
     R"({"law": "ngo-hong-smc", "training": "c1-waves",
         "keys": {"k_smc_N": {"min": 1, "max": 400}},
         "search": {"local": {"initial_step": 0.75}}})",
     "/search/local/initial_step",
     "LN_BOBYQA needs initial_step <= 0.5 (half the unit cube's width), got 0.75"},
    // Limits and weights that would make the objective infinite.
    {"chattering-limit-tiny",
     R"({"law": "ngo-hong-smc", "training": "c1-waves",
         "keys": {"k_smc_N": {"min": 1, "max": 400}},
         "objective": {"chattering_limit_N_per_s": 1e-308}})",
     "/objective/chattering_limit_N_per_s",
     "must be >= 1e-06 (a smaller limit makes the penalty overflow), got 1e-308"},
    {"weight-huge",
     R"({"law": "ngo-hong-smc", "training": "c1-waves",
         "keys": {"k_smc_N": {"min": 1, "max": 400}},
         "objective": {"tracking_weight_s": 1e308}})",
     "/objective/tracking_weight_s", "must be in [0, 1e+06], got 1e+308"},
    {"set-without-equals",
     R"({"law": "ngo-hong-smc", "training": "c1-waves", "set": ["/simulation/duration_s"],
         "keys": {"k_smc_N": {"min": 1, "max": 400}}})",
     "/set/0", "expected /json/pointer=value, got '/simulation/duration_s'"},
    {"no-keys", R"({"law": "ngo-hong-smc", "training": "c1-waves", "keys": {}})", "/keys",
     "must name at least one gain-set key to tune"},
    {"empty-training",
     R"({"law": "ngo-hong-smc", "training": [], "keys": {"k_smc_N": {"min": 1, "max": 400}}})",
     "/training",
     "expected a scenario (shipped name or file), a non-empty list of them or {\"sweep\": file}, "
     "got an empty array"},
    {"unknown-training",
     R"({"law": "ngo-hong-smc", "training": ["c1-wave"], "keys": {"k_smc_N": {"min": 1, "max": 400}}})",
     "/training/0",
     "unknown shipped scenario 'c1-wave' (shipped: c1-waves, c2-uncertainty, c3-initial-swing, "
     "c4-impact, harsh, rig-harsh; a file needs a '/' or a .json suffix)"},
};

TEST_F(TuneCli, BadTuneFilesAreExit2WithFilePointerAndReason) {
  for (const BadTune& c : kBadTunes) {
    const std::string file = Write(std::string(c.name) + ".json", c.text);
    // --check refuses exactly what the tune refuses.
    for (const std::string check : {"", " --check"}) {
      const CliResult r = Run("tune " + Quote(file) + check + " --out " + Quote(Path("out")));
      EXPECT_EQ(r.exit_code, 2) << c.name << check << ": " << r.err;
      EXPECT_EQ(r.err, "cranebench: error: " + file + ":" + c.pointer + ": " + c.reason + "\n")
          << c.name << check;
      EXPECT_FALSE(fs::exists(Path("out"))) << c.name << check;
    }
  }
}

// A gain set named as a training scenario, a scenario named as the gains: the message says which
// kind the file is (scenarios/reader/document_kind.hpp). It said "unknown key 'controllers'" and
// nothing of the kind.
TEST_F(TuneCli, AFileOfAnotherKindIsNamedAsSuch) {
  const std::string keys = R"("keys": {"k_smc_N": {"min": 1, "max": 400}})";
  const std::string gain_set = Write("my-gains.json", R"({"lambda1": [220, 150], "alpha": 3})");
  const std::string scenario =
      Write("my-scenario.json", R"({"controllers": ["passive"], "plant": {"payload_mass_kg": 1}})");
  const std::string gain_set_hint =
      "(this looks like a gain set, not a scenario: give it with --gains, or name it in a "
      "\"gains\" member; `validate` reads a file as a gain set when it sits in a folder named "
      "gains/)";
  struct Case {
    std::string name, members, message;
  };
  const std::vector<Case> cases = {
      {"training-gain-set", R"("training": "my-gains.json", "integrator": "scenario")",
       gain_set + ":/alpha: unknown key 'alpha' " + gain_set_hint},
      {"training-shipped-gain-set", R"("training": ["paper"])",
       ":/training/0: unknown shipped scenario 'paper' (shipped: c1-waves, c2-uncertainty, "
       "c3-initial-swing, c4-impact, harsh, rig-harsh; a file needs a '/' or a .json suffix; "
       "'paper' is a shipped gain set, not a scenario)"},
      {"gains-scenario", R"("training": "c1-waves", "gains": "my-scenario.json")",
       scenario + ":/controllers: unknown key 'controllers' (this looks like a scenario, not a "
                  "gain set: run it with `cranebench run`, or name it in a sweep's \"base\" or a "
                  "tune's \"training\")"},
      {"gains-shipped-scenario", R"("training": "c1-waves", "gains": "c1-waves")",
       ":/gains: unknown gain set 'c1-waves' (shipped: paper, paper-saturated, retuned; 'c1-waves' "
       "is a shipped scenario, not a gain set)"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string file =
        Write(c.name + ".json", R"({"law": "ngo-hong-smc", )" + c.members + ", " + keys + "}");
    const CliResult r = Run("tune " + Quote(file) + " --check");
    EXPECT_EQ(r.exit_code, 2);
    // ":/pointer: ...": a message about the tune file itself.
    EXPECT_EQ(r.err, "cranebench: error: " + (c.message[0] == ':' ? file : "") + c.message + "\n");
  }
}

}  // namespace
