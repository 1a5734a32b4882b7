// `cranebench tune` in the library (harness/tune): the objective against its formula on hand-built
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
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/format.hpp"
#include "harness/batch/batch.hpp"
#include "harness/tune/tune.hpp"
#include "support/errors.hpp"
#include "support/output_files.hpp"
#include "support/scratch_dir.hpp"

namespace cranebench {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using test_support::ErrorOf;
using test_support::ReadText;

// --- The objective (harness/tune/objective.hpp) on hand-built runs ---------------------------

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

class Tuning : public test_support::ScratchTest {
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

TEST_F(Tuning, FindsTheOptimumOfAOneKeyProblemThatADenseScanFinds) {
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

TEST_F(Tuning, TheSameFileGivesTheSameLogAndGainsOnOneAndTwoWorkers) {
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

TEST_F(Tuning, ResumingATruncatedOrTornLogGivesExactlyTheUninterruptedResult) {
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

TEST_F(Tuning, ALogOfAnotherTuneOrOneThatDoesNotContinueTheSearchIsRefused) {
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
  EXPECT_EQ(refused.rfind(log_file + ":/: line 1: this log was written for another tune file or "
                                     "cranebench version (its first line: ",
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
            (dir_ / "garbled" / "tune-log.jsonl").string() + ":/: line 3: /stage: missing");
}

// The `n`-th line of a log (the header is line 1), and the log with it replaced.
std::string LogLine(const std::string& log, std::size_t n) {
  const std::size_t begin = n == 1 ? 0 : LogPrefix(log, n - 1).size();
  return log.substr(begin, log.find('\n', begin) - begin);
}
std::string WithLogLine(const std::string& log, std::size_t n, const std::string& line) {
  const std::size_t begin = n == 1 ? 0 : LogPrefix(log, n - 1).size();
  return log.substr(0, begin) + line + log.substr(log.find('\n', begin));
}

// A line's gains, objective and terms follow from its point and its runs: an edited line is
// refused at its own line (the file, the line, the member), before anything is written, instead
// of being trusted into best-gains.json (gains) or steering the search until a later line no
// longer matches ("another build of NLopt?"). Malformed members are named by their pointer.
TEST_F(Tuning, AnEditedOrMalformedLogLineIsRefusedAtItsOwnLine) {
  const TuneDefinition t = Load("two.json", kTwoKeys);
  const TuneResult full = Tune(t, "full", 1);
  const std::string log = ReadText(dir_ / "full" / "tune-log.jsonl");
  const std::size_t best_line = full.evaluations[*full.best].index + 1;
  const auto refusal = [&](const std::string& name, const std::string& text) {
    Write(name + "/tune-log.jsonl", text);
    const std::string message = ErrorOf([&] { (void)Tune(t, name, 1); });
    EXPECT_FALSE(fs::exists(dir_ / name / "best-gains.json")) << name;
    EXPECT_EQ(ReadText(dir_ / name / "tune-log.jsonl"), text) << name;
    const std::string prefix = (dir_ / name / "tune-log.jsonl").string() + ":/: ";
    EXPECT_EQ(message.rfind(prefix, 0), 0u) << message;
    return message.substr(std::min(prefix.size(), message.size()));
  };
  const std::string kEdited =
      ": the line was edited or damaged; use another --out, or delete the "
      "log to start over";

  // The best line's gains, with a key a tune may not vary.
  json best = json::parse(LogLine(log, best_line));
  const std::string gains = best.at("gains").dump();
  best["gains"]["force_limit_N"] = 1000;
  EXPECT_EQ(refusal("gains", WithLogLine(log, best_line, best.dump())),
            "line " + std::to_string(best_line) + ": /gains: " + best.at("gains").dump() +
                " are not the gains of the line's point, " + gains + kEdited);

  // An objective on line 6: named there, not where the search parts from the log.
  json sixth = json::parse(LogLine(log, 6));
  const double objective = sixth.at("objective_s").get<double>();
  sixth["objective_s"] = objective - 0.5;
  EXPECT_EQ(refusal("objective", WithLogLine(log, 6, sixth.dump())),
            "line 6: /objective_s: " + FormatNumber(objective - 0.5) +
                " is not what the line's runs score, " + FormatNumber(objective) + kEdited);

  // A byte-order mark before the header, which a quote of the line would not show.
  EXPECT_EQ(refusal("bom", "\xEF\xBB\xBF" + log),
            "line 1: starts with a UTF-8 byte-order mark (bytes EF BB BF), which a tune log never "
            "holds (was it saved by an editor?): remove it, or delete the log to start over");

  // The point as decimals.
  json third = json::parse(LogLine(log, 3));
  third["u"][0] = 0.5;
  EXPECT_EQ(refusal("decimal", WithLogLine(log, 3, third.dump())),
            "line 3: /u/0: expected the point as a C99 hex float string (\"0x1.8p-1\", as "
            "written), got number 0.5");
  // A metric of the wrong type.
  third = json::parse(LogLine(log, 3));
  third["runs"][0]["t_red_s"][0] = "1.2";
  EXPECT_EQ(refusal("metric", WithLogLine(log, 3, third.dump())),
            "line 3: /runs/0/t_red_s/0: expected a number or null, got string \"1.2\"");
}

// A non-finite objective (an overflowing penalty) is data: the log holds it as "inf" and reading
// the line gives it back, so a resume does not fail on a null where a number belongs.
TEST(TuneLog, ANonFiniteObjectiveIsWrittenAndReadBack) {
  TuneEvaluation e;
  e.index = 1;
  e.stage = "start";
  e.u = {0.5};
  e.gains = {{"alpha", 3.0}};
  e.score.objective_s = std::numeric_limits<double>::infinity();
  e.score.time_s = 2.0;
  e.score.chattering_s = std::numeric_limits<double>::infinity();
  e.score.tracking_s = std::numeric_limits<double>::quiet_NaN();
  e.best_s = e.score.objective_s;
  const std::string line = TuneLogLine(e);
  EXPECT_NE(line.find(R"("objective_s":"inf","time_s":2.0,"chattering_s":"inf",)"
                      R"("tracking_s":"nan")"),
            std::string::npos)
      << line;
  const TuneEvaluation back = ParseTuneLogLine(line, "log.jsonl", 2);
  EXPECT_EQ(back.score.objective_s, std::numeric_limits<double>::infinity());
  EXPECT_EQ(back.score.chattering_s, std::numeric_limits<double>::infinity());
  EXPECT_TRUE(std::isnan(back.score.tracking_s));
  EXPECT_EQ(back.best_s, std::numeric_limits<double>::infinity());
  EXPECT_EQ(back.score.time_s, 2.0);
  // The log reads it back on a resume.
  test_support::ScratchDir dir;
  const std::string header = R"({"cranebench_tune_log":1})";
  dir.Write("tune-log.jsonl", header + "\n" + line + "\n");
  const TuneLog log(dir.path() / "tune-log.jsonl", header);
  ASSERT_EQ(log.earlier().size(), 1u);
  EXPECT_EQ(log.earlier()[0].score.objective_s, std::numeric_limits<double>::infinity());
  EXPECT_EQ(ErrorOf([&] {
              (void)ParseTuneLogLine(R"({"evaluation":1,"stage":"start","u":[],)"
                                     R"("gains":{},"objective_s":"infinite"})",
                                     "log.jsonl", 2);
            }),
            "log.jsonl:/: line 2: /objective_s: expected a number (or \"inf\", \"-inf\", "
            "\"nan\"), got string \"infinite\"");
}

// Every local algorithm runs with the largest first step the reader accepts for it (BOBYQA's is
// 0.5: NLopt refuses more), so what --check accepts the tune does not fail on.
TEST_F(Tuning, EveryLocalAlgorithmRunsWithTheLargestInitialStepTheReaderAccepts) {
  for (const std::string& algorithm : LocalTuneAlgorithms()) {
    const std::string step = algorithm == "LN_BOBYQA" ? "0.5" : "1";
    const TuneDefinition t = Load(algorithm + ".json", R"({
      "law": "ngo-hong-smc", "training": ["c3-initial-swing"], "gains": "retuned",
      "set": ["/simulation/duration_s=1"],
      "keys": {"k_smc_N": {"min": 1, "max": 400, "scale": "log", "start": [80, 80]}},
      "search": {"global": {"evaluations": 2},
                 "local": {"algorithm": ")" + algorithm + R"(", "initial_step": )" +
                                                           step + R"(}},
      "budget": {"evaluations": 8}})");
    TuneResult r;
    EXPECT_EQ(ErrorOf([&] { r = Tune(t, "out-" + algorithm); }), test_support::kNoError)
        << algorithm;
    ASSERT_EQ(r.stages.size(), 2u) << algorithm;
    EXPECT_EQ(r.stages[1].stage, "local");
    EXPECT_GT(r.stages[1].evaluations, 0u) << algorithm;
    EXPECT_TRUE(r.committed) << algorithm;
  }
  const std::string bobyqa = Write("bobyqa.json", R"({
      "law": "ngo-hong-smc", "training": ["c3-initial-swing"],
      "keys": {"k_smc_N": {"min": 1, "max": 400}},
      "search": {"local": {"initial_step": 0.5000001}}})");
  EXPECT_EQ(ErrorOf([&] { (void)LoadTune(bobyqa); }),
            bobyqa +
                ":/search/local/initial_step: LN_BOBYQA needs initial_step <= 0.5 (half the "
                "unit cube's width), got 0.5000001");
}

// The counts of an invocation: a point asked for again (CRS2 starts its population with the
// start point) is answered, not run, and is not counted as simulated.
TEST_F(Tuning, APointAskedForAgainIsCountedAsCachedNotSimulated) {
  const TuneDefinition t = Load("two.json", kTwoKeys);
  const TuneResult r = Tune(t, "out", 1);
  EXPECT_GT(r.cached, 0u);
  EXPECT_EQ(r.simulated + r.cached + r.replayed, r.evaluations.size());
  const json timing = json::parse(ReadText(dir_ / "out" / "tune.json")).at("timing");
  EXPECT_EQ(timing.at("evaluations_simulated"), r.simulated);
  EXPECT_EQ(timing.at("evaluations_cached"), r.cached);
  // The distinct points are what ran.
  std::set<std::vector<double>> points;
  for (const TuneEvaluation& e : r.evaluations) points.insert(e.u);
  EXPECT_EQ(r.simulated, points.size());
}

TEST_F(Tuning, CancelledBeforeTheFirstEvaluationWritesOnlyTheLogHeader) {
  const TuneDefinition t = Load("two.json", kTwoKeys);
  const std::atomic<bool> cancel{true};
  const TuneResult r = Tune(t, "out", 1, &cancel);
  EXPECT_EQ(r.stop, TuneStop::kInterrupted);
  EXPECT_FALSE(r.committed);
  EXPECT_TRUE(r.evaluations.empty());
  EXPECT_EQ(ReadText(dir_ / "out" / "tune-log.jsonl"), TuneLogHeader(t) + "\n");
  EXPECT_FALSE(fs::exists(dir_ / "out" / "best-gains.json"));
}

// A parent's relative paths are the parent's (as its own extends are, and as a scenario's are):
// its "gains" and its training entries name files beside it, even when the extending file's
// folder holds files of the same names.
TEST_F(Tuning, AParentsRelativePathsResolveFromTheParentsFolder) {
  Write("g1/start.json", R"({"extends": "retuned", "k_smc_N": [70, 70]})");
  Write("g2/start.json", R"({"extends": "retuned", "k_smc_N": [60, 60]})");
  Write("g1/s.json", R"({"extends": "c3-initial-swing", "simulation": {"duration_s": 2}})");
  Write("g1/sweep.json", R"({"base": "s.json",
    "axes": [{"name": "m", "pointer": "/plant/payload_mass_kg", "values": [0.5, 1]}]})");
  Write("g1/parent.json", R"({"law": "ngo-hong-smc", "gains": "start.json",
    "training": ["s.json"], "keys": {"k_smc_N": {"min": 1, "max": 400, "axes": "tied"}}})");
  const TuneDefinition t = Load("g2/child.json", R"({"extends": "../g1/parent.json"})");
  EXPECT_EQ(t.gains, (dir_ / "g2" / ".." / "g1" / "start.json").lexically_normal().string());
  ASSERT_EQ(t.parameters.size(), 1u);
  EXPECT_EQ(t.parameters[0].start, 70.0);  // g1's start.json, not g2's
  ASSERT_EQ(t.training.size(), 1u);
  EXPECT_EQ(t.training[0].file, (dir_ / "g1" / "s.json").string());
  EXPECT_EQ(t.training[0].simulation.duration_s, 2.0);

  Write("g1/parent-sweep.json", R"({"law": "ngo-hong-smc", "gains": "start.json",
    "training": {"sweep": "sweep.json"},
    "keys": {"k_smc_N": {"min": 1, "max": 400, "axes": "tied"}}})");
  const TuneDefinition from_sweep =
      Load("g2/child-sweep.json", R"({"extends": "../g1/parent-sweep.json"})");
  EXPECT_EQ(from_sweep.training_sweep, (dir_ / "g1" / "sweep.json").string());
  EXPECT_EQ(from_sweep.training.size(), 2u);
  // What the child sets itself is the child's.
  Write("g2/s2.json", R"({"extends": "c3-initial-swing", "simulation": {"duration_s": 3}})");
  const TuneDefinition own =
      Load("g2/own.json", R"({"extends": "../g1/parent.json", "training": ["s2.json"]})");
  EXPECT_EQ(own.training.at(0).file, (dir_ / "g2" / "s2.json").string());
  EXPECT_EQ(own.parameters[0].start, 70.0);
}

// A null deletes a key the extended file tunes (tune all of the parent's keys but one); a null
// for a name that is no tunable key of the law is still an unknown key, named where it is written.
TEST_F(Tuning, ANullDeletesAnExtendedKeyAndATypoIsStillAnUnknownKey) {
  Write("s.json", R"({"extends": "c3-initial-swing", "simulation": {"duration_s": 2}})");
  Write("parent.json", R"({"law": "ngo-hong-smc", "gains": "retuned", "training": ["s.json"],
    "keys": {"k_smc_N": {"min": 1, "max": 400}, "boundary_layer": {"min": 0.01, "max": 5}}})");
  const TuneDefinition t =
      Load("child.json", R"({"extends": "parent.json", "keys": {"k_smc_N": null}})");
  ASSERT_EQ(t.parameters.size(), 2u);
  EXPECT_EQ(t.parameters[0].name, "boundary_layer/0");
  EXPECT_EQ(t.parameters[1].name, "boundary_layer/1");
  const std::string typo = Write("typo.json", R"({"extends": "parent.json",
    "keys": {"k_smc": null}})");
  const std::string error = ErrorOf([&] { (void)LoadTune(typo); });
  EXPECT_NE(error.find("typo.json:/keys/k_smc: unknown key 'k_smc'"), std::string::npos) << error;
  EXPECT_NE(error.find("did you mean 'k_smc_N'"), std::string::npos) << error;
}

// The shipped fair-comparison study (b) extended from another folder: its "gains" is still the
// study (a) result beside the repository's results/, named from the shipped file's folder.
TEST_F(Tuning, AShippedTuneFileExtendedFromElsewhereKeepsItsOwnPaths) {
  const fs::path shipped =
      fs::path(CRANEBENCH_SOURCE_DIR) / "scenarios" / "tune" / "fair" / "b-zhu-khayati-asmc.json";
  ASSERT_TRUE(fs::exists(shipped));
  const std::string child =
      Write("elsewhere/child.json", json({{"extends", fs::absolute(shipped).string()}}).dump());
  const std::string expected =
      (fs::absolute(shipped).parent_path() / "../../../results/fair/a-zhu-khayati-asmc.json")
          .string();
  ASSERT_TRUE(fs::exists(expected));
  TuneDefinition t;
  EXPECT_EQ(ErrorOf([&] { t = LoadTune(child); }), test_support::kNoError);
  EXPECT_EQ(t.gains, expected);
}

TEST(TuneParameter, MapsTheUnitIntervalOntoTheBoundsAndTheStartExactly) {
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
