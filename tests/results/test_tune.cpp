// `cranebench tune` in the library (results/tune): the objective against its formula on hand-built
// runs; a one-key problem whose optimum a dense scan finds independently of NLopt; determinism
// across worker counts; resume from a truncated and from a torn log giving exactly the
// uninterrupted result; a log of another tune, and one that does not continue the search, refused.
// Training runs are 2–4 s of c3-initial-swing on the fast path: a few seconds per test.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "results/batch/batch.hpp"
#include "results/tune/tune.hpp"
#include "support/errors.hpp"
#include "support/output_files.hpp"
#include "support/scratch_dir.hpp"

namespace cranebench {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using test_support::ErrorOf;
using test_support::ReadText;

// --- The objective (results/tune/objective.hpp) on hand-built runs ---------------------------

Scenario TwoWindowScenario(const std::string& name) {
  Scenario sc;
  sc.name = name;
  sc.simulation.duration_s = 100.0;
  sc.window_starts_s = {0.0, 50.0};
  return sc;
}

RunSummary HandBuiltRun(const std::string& name, RunStatus status, std::optional<double> t0,
                        std::optional<double> t1, double chattering, double tracking) {
  RunSummary r;
  r.scenario = name;
  r.outcome.status = status;
  r.metrics.windows.resize(2);
  r.metrics.windows[0].t_red_swing_s[0] = t0;
  r.metrics.windows[1].t_red_swing_s[0] = t1;
  r.metrics.chattering_ux_N_per_s = chattering / 2;
  r.metrics.chattering_uy_N_per_s = chattering / 2;
  r.metrics.rms_tracking_error_after_5s_m = tracking;
  return r;
}

TEST(TuneObjective, NeverCountsTheWindowLengthAndPenaltiesAreRelativeExcesses) {
  const std::vector<Scenario> training = {TwoWindowScenario("a"), TwoWindowScenario("b"),
                                          TwoWindowScenario("c")};
  TuneObjective o;
  o.chattering_limit_N_per_s = 100.0;
  o.chattering_weight_s = 10.0;
  o.tracking_limit_m = 0.01;
  o.tracking_weight_s = 20.0;
  o.failure_weight_s = 30.0;
  const std::vector<RunSummary> runs = {
      HandBuiltRun("a", RunStatus::kOk, 2.0, std::nullopt, 150.0, 0.005),  // never after the impact
      HandBuiltRun("b", RunStatus::kOk, 4.0, 1.0, 50.0, 0.03),
      HandBuiltRun("c", RunStatus::kFailed, 1.0, 1.0, 1e6, 1.0)};  // failed: no credit, not scored
  const TuneScore s = ScoreTrainingRuns(o, training, runs);
  // J_time = (2 + 50 + 4 + 1 + 50 + 50) / 6 windows.
  EXPECT_DOUBLE_EQ(s.time_s, 157.0 / 6.0);
  EXPECT_DOUBLE_EQ(s.chattering_s, 10.0 * (150.0 / 100.0 - 1.0) / 3.0);  // run a only
  EXPECT_DOUBLE_EQ(s.tracking_s, 20.0 * (0.03 / 0.01 - 1.0) / 3.0);      // run b only
  EXPECT_DOUBLE_EQ(s.failure_s, 30.0 / 3.0);
  EXPECT_DOUBLE_EQ(s.objective_s, s.time_s + s.chattering_s + s.tracking_s + s.failure_s);
  ASSERT_EQ(s.runs.size(), 3u);
  EXPECT_EQ(s.runs[0].t_red_s, (std::vector<std::optional<double>>{2.0, std::nullopt}));
  EXPECT_EQ(s.runs[2].t_red_s, (std::vector<std::optional<double>>{std::nullopt, std::nullopt}));
  EXPECT_EQ(s.runs[2].status, "failed");
  EXPECT_DOUBLE_EQ(*s.runs[0].chattering_N_per_s, 150.0);
}

// --- The search on real runs ------------------------------------------------------------------

class TuneTest : public test_support::ScratchTest {
 protected:
  TuneDefinition Load(const std::string& name, const std::string& text) {
    return LoadTune(Write(name, text));
  }
  TuneResult Tune(const TuneDefinition& t, const std::string& out, unsigned jobs = 1,
                  const std::atomic<bool>* cancel = nullptr) {
    TuneSettings settings;
    settings.jobs = jobs;
    settings.out_dir = dir_ / out;
    settings.cancel = cancel;
    return RunTune(t, settings);
  }
};

// One key, the SMC's switching gain on both axes (tied), on a 4 s initial swing, with a low
// chattering limit: the swing-reduction time falls as the gain grows, the chattering rises, and
// above the limit (20 N/s) its penalty (10 s per 100 % excess) dominates, so the optimum is the
// largest gain within the limit (about 10.2 here).
constexpr const char* kOneKey = R"({
  "law": "ngo-hong-smc", "training": ["c3-initial-swing"], "gains": "retuned",
  "set": ["/simulation/duration_s=4"],
  "keys": {"k_smc_N": {"min": 1, "max": 400, "scale": "log", "axes": "tied", "start": 80}},
  "objective": {"chattering_limit_N_per_s": 20, "chattering_weight_s": 10},
  "search": {"global": {"evaluations": 30}, "local": {"xtol": 1e-6}},
  "budget": {"evaluations": 80}
})";

TEST_F(TuneTest, FindsTheOptimumOfAOneKeyProblemThatADenseScanFinds) {
  const TuneDefinition t = Load("one.json", kOneKey);
  ASSERT_EQ(t.parameters.size(), 1u);
  const TuneParameter& p = t.parameters[0];
  // The scan: 400 points on the search's own unit interval, each one batch of the training run,
  // scored by the objective; no NLopt.
  const Plant plant(t.training[0].plant, t.training[0].ship, t.training[0].disturbances);
  constexpr int kScan = 400;
  std::vector<double> scan_u, scan_j;
  for (int i = 0; i < kScan; ++i) {
    const double u = static_cast<double>(i) / (kScan - 1);
    const GainSet gains = LoadTuneGainSet(t, t.training[0], TuneGainPatch(t, {p.ValueAt(u)}));
    const RunSpec spec{&t.training[0], &gains, &plant, t.law};
    std::vector<RunSummary> runs;
    SimulateRuns({spec}, 1, RunnerSettings{0, nullptr, {}},
                 [&](std::size_t, FinishedRun& f) { runs.push_back(f.summary); });
    scan_u.push_back(u);
    scan_j.push_back(ScoreTrainingRuns(t.objective, t.training, runs).objective_s);
  }
  const std::size_t arg = std::min_element(scan_j.begin(), scan_j.end()) - scan_j.begin();
  const double best_j = scan_j[arg];
  const double k_scan = p.ValueAt(scan_u[arg]);
  ASSERT_GT(k_scan, 5.0);  // an interior optimum, far from both bounds
  ASSERT_LT(k_scan, 20.0);
  // t_red moves in whole samples (1 ms), so J is flat in places: the tolerance is 5 ms of J, and
  // the gains the tune may return are those of the scan's points within it (with a grid step,
  // 1/399 of the log range, 1.5 % in k, on either side).
  constexpr double kTolerance = 0.005;
  double u_low = 1.0, u_high = 0.0;
  for (int i = 0; i < kScan; ++i) {
    if (scan_j[i] <= best_j + kTolerance) {
      u_low = std::min(u_low, scan_u[i]);
      u_high = std::max(u_high, scan_u[i]);
    }
  }
  ASSERT_LT(p.ValueAt(u_high) / p.ValueAt(u_low), 1.25);  // a narrow optimum: the test can fail

  const TuneResult r = Tune(t, "out");
  ASSERT_TRUE(r.best);
  EXPECT_TRUE(r.complete());
  const TuneEvaluation& best = r.evaluations[*r.best];
  const double k_tune = best.gains.at("k_smc_N").at(0).get<double>();
  EXPECT_LE(best.score.objective_s, best_j + kTolerance)
      << "k_tune " << k_tune << ", k_scan " << k_scan;
  const double step = 1.0 / (kScan - 1);
  EXPECT_GE(k_tune, p.ValueAt(u_low - step)) << "k_scan " << k_scan;
  EXPECT_LE(k_tune, p.ValueAt(u_high + step)) << "k_scan " << k_scan;
  std::printf(
      "one-key optimum: tune k = %.4f, J = %.4f s (%zu evaluations); scan k = %.4f, "
      "J = %.4f s, within 5 ms of it for k in [%.4f, %.4f]\n",
      k_tune, best.score.objective_s, r.evaluations.size(), k_scan, best_j, p.ValueAt(u_low),
      p.ValueAt(u_high));
  // No chattering penalty at the optimum (it sits at the limit, from below).
  EXPECT_LT(best.score.chattering_s, 0.01);
}

// Two keys, two training scenarios of 2 s: the cases below need a search, not its quality.
constexpr const char* kTwoKeys = R"({
  "law": "ngo-hong-smc", "training": ["c3-initial-swing", "c1-waves"], "gains": "retuned",
  "set": ["/simulation/duration_s=3"],
  "keys": {"k_smc_N": {"min": 1, "max": 400, "scale": "log", "axes": "tied", "start": 80},
           "boundary_layer": {"min": [0.05, 0.05], "max": [2, 2], "scale": "log"}},
  "objective": {"chattering_limit_N_per_s": 30},
  "budget": {"evaluations": 24}
})";

TEST_F(TuneTest, TheSameFileGivesTheSameLogAndGainsOnOneAndTwoWorkers) {
  const TuneDefinition t = Load("two.json", kTwoKeys);
  const TuneResult one = Tune(t, "jobs1", 1);
  const TuneResult two = Tune(t, "jobs2", 2);
  EXPECT_EQ(one.evaluations.size(), 24u);
  EXPECT_EQ(ReadText(dir_ / "jobs1" / "tune-log.jsonl"),
            ReadText(dir_ / "jobs2" / "tune-log.jsonl"));
  EXPECT_EQ(ReadText(dir_ / "jobs1" / "best-gains.json"),
            ReadText(dir_ / "jobs2" / "best-gains.json"));
  // The summary too, but for its wall times and the folder it names.
  const auto summary = [&](const std::string& out) {
    json s = test_support::WithoutTiming(json::parse(ReadText(dir_ / out / "tune.json")));
    s.erase("best_gains_file");
    s.erase("log_file");
    return s;
  };
  EXPECT_EQ(summary("jobs1"), summary("jobs2"));
  // The best gain set is a gain set the loader reads, with the tuned values in it.
  const GainSet g = LoadGainSet((dir_ / "jobs1" / "best-gains.json").string());
  const TuneEvaluation& best = one.evaluations[*one.best];
  EXPECT_EQ(json(std::vector<double>{g.gains.k_smc_N[0], g.gains.k_smc_N[1]}),
            best.gains.at("k_smc_N"));
  EXPECT_NE(g.resolved.at("description").get<std::string>().find("seed 1"), std::string::npos);
}

// The first `lines` lines of a log (the header is line 1), and `extra` bytes of the next.
std::string LogPrefix(const std::string& log, std::size_t lines, std::size_t extra = 0) {
  std::size_t end = 0;
  for (std::size_t i = 0; i < lines; ++i) end = log.find('\n', end) + 1;
  return log.substr(0, end + extra);
}

TEST_F(TuneTest, ResumingATruncatedOrTornLogGivesExactlyTheUninterruptedResult) {
  const TuneDefinition t = Load("two.json", kTwoKeys);
  const TuneResult full = Tune(t, "full", 2);
  const std::string log = ReadText(dir_ / "full" / "tune-log.jsonl");
  const std::string gains = ReadText(dir_ / "full" / "best-gains.json");
  // After the start point and 7 evaluations (in the global stage), and in the middle of the
  // local stage with a torn line (half of evaluation 20 written).
  for (const auto& [name, text] : std::vector<std::pair<std::string, std::string>>{
           {"cut", LogPrefix(log, 9)}, {"torn", LogPrefix(log, 20, 40)}}) {
    Write(name + "/tune-log.jsonl", text);
    const TuneResult resumed = Tune(t, name, 1);
    EXPECT_EQ(resumed.replayed, name == "cut" ? 8u : 19u) << name;
    EXPECT_EQ(resumed.dropped_torn_line, name == "torn") << name;
    EXPECT_EQ(ReadText(dir_ / name / "tune-log.jsonl"), log) << name;
    EXPECT_EQ(ReadText(dir_ / name / "best-gains.json"), gains) << name;
  }
  // A finished tune run again replays everything and writes the same gains.
  const TuneResult again = Tune(t, "full", 1);
  EXPECT_EQ(again.simulated, 0u);
  EXPECT_EQ(ReadText(dir_ / "full" / "best-gains.json"), gains);
  EXPECT_EQ(full.evaluations.size(), again.evaluations.size());
}

TEST_F(TuneTest, ALogOfAnotherTuneOrOneThatDoesNotContinueTheSearchIsRefused) {
  const TuneDefinition t = Load("two.json", kTwoKeys);
  (void)Tune(t, "out", 1);
  const std::string log_file = (dir_ / "out" / "tune-log.jsonl").string();
  const std::string log = ReadText(log_file);
  // Another objective: another hash, refused before any run, the log left as it was.
  std::string other = kTwoKeys;
  other.replace(other.find("\"chattering_limit_N_per_s\": 30"), 30,
                "\"chattering_limit_N_per_s\": 31");
  const TuneDefinition t2 = Load("other.json", other);
  EXPECT_NE(t2.hash, t.hash);
  const std::string refused = ErrorOf([&] { (void)Tune(t2, "out", 1); });
  EXPECT_EQ(refused.rfind(log_file + ":/: this log was written for another tune file or cranebench "
                                     "version (its first line: ",
                          0),
            0u)
      << refused;
  EXPECT_NE(refused.find("use another --out, or delete the log to start over"), std::string::npos);
  EXPECT_EQ(ReadText(log_file), log);
  // Evaluation 3's point changed by one ulp: the replay notices.
  std::string tampered = LogPrefix(log, 4);
  const std::size_t u = tampered.rfind("\"u\":[\"") + 6;
  const std::size_t hex_end = tampered.find('p', u);
  tampered[hex_end - 1] = tampered[hex_end - 1] == '1' ? '2' : '1';
  Write("tampered/tune-log.jsonl", tampered);
  const std::string mismatch = ErrorOf([&] { (void)Tune(t, "tampered", 1); });
  EXPECT_NE(mismatch.find(":/: line 4: evaluation 3 of the log was global ["), std::string::npos)
      << mismatch;
  EXPECT_NE(mismatch.find("the log does not continue this search"), std::string::npos) << mismatch;
  // A complete line that is not a log line.
  Write("garbled/tune-log.jsonl", LogPrefix(log, 2) + "{\"evaluation\": 2}\n");
  EXPECT_EQ(ErrorOf([&] { (void)Tune(t, "garbled", 1); }),
            (dir_ / "garbled" / "tune-log.jsonl").string() +
                ":/: line 3: not a tune log line: [json.exception.out_of_range.403] key 'stage' "
                "not found");
}

TEST_F(TuneTest, CancelledBeforeTheFirstEvaluationWritesOnlyTheLogHeader) {
  const TuneDefinition t = Load("two.json", kTwoKeys);
  const std::atomic<bool> cancel{true};
  const TuneResult r = Tune(t, "out", 1, &cancel);
  EXPECT_EQ(r.stop, TuneStop::kInterrupted);
  EXPECT_FALSE(r.committed);
  EXPECT_TRUE(r.evaluations.empty());
  EXPECT_EQ(ReadText(dir_ / "out" / "tune-log.jsonl"), TuneLogHeader(t) + "\n");
  EXPECT_FALSE(fs::exists(dir_ / "out" / "best-gains.json"));
}

TEST(TuneParameterTest, MapsTheUnitIntervalOntoTheBoundsAndTheStartExactly) {
  TuneParameter p;
  p.min = 0.5;
  p.max = 400.0;
  p.start = 80.0;
  p.scale = TuneScale::kLog;
  EXPECT_EQ(p.ValueAt(0.0), 0.5);
  EXPECT_EQ(p.ValueAt(1.0), 400.0);  // clamped: exp(log(400)) may round above it
  EXPECT_EQ(p.ValueAt(p.UnitOf(80.0)), 80.0);
  EXPECT_NEAR(p.ValueAt(0.5), std::sqrt(0.5 * 400.0), 1e-12);
  p.scale = TuneScale::kLinear;
  EXPECT_DOUBLE_EQ(p.ValueAt(0.25), 0.5 + 0.25 * 399.5);
  EXPECT_EQ(HexDouble(0.1), "0x1.999999999999ap-4");
  EXPECT_EQ(ParseHexDouble("0x1.999999999999ap-4"), 0.1);
  EXPECT_EQ(ParseHexDouble("0x1.999999999999ap-4 "), std::nullopt);
}

}  // namespace
}  // namespace cranebench
