#include "harness/tune/tune.hpp"

#include <bit>
#include <chrono>
#include <cstdint>
#include <exception>
#include <map>
#include <memory>
#include <stdexcept>
#include <utility>

#include <nlopt.hpp>

#include "core/clock.hpp"
#include "core/error.hpp"
#include "core/format.hpp"
#include "core/parallel.hpp"
#include "harness/batch/batch.hpp"
#include "json/json_text.hpp"
#include "output/atomic_file.hpp"
#include "output/folder_lock.hpp"
#include "output/output_commit.hpp"

namespace cranebench {

namespace fs = std::filesystem;
using nlohmann::json;
using nlohmann::ordered_json;

namespace {

nlopt::algorithm AlgorithmNamed(const std::string& name) {
  static const std::vector<std::pair<std::string, nlopt::algorithm>> table = {
      {"GN_CRS2_LM", nlopt::GN_CRS2_LM},   {"GN_ESCH", nlopt::GN_ESCH},
      {"GN_DIRECT_L", nlopt::GN_DIRECT_L}, {"GN_DIRECT_L_RAND", nlopt::GN_DIRECT_L_RAND},
      {"GN_ISRES", nlopt::GN_ISRES},       {"LN_BOBYQA", nlopt::LN_BOBYQA},
      {"LN_SBPLX", nlopt::LN_SBPLX},       {"LN_NELDERMEAD", nlopt::LN_NELDERMEAD},
      {"LN_COBYLA", nlopt::LN_COBYLA}};
  for (const auto& [n, a] : table) {
    if (n == name) return a;
  }
  throw std::logic_error("no NLopt algorithm named " + name);  // the reader checked the name
}

std::string ResultName(nlopt::result r) {
  switch (r) {
    case nlopt::SUCCESS:
      return "SUCCESS";
    case nlopt::STOPVAL_REACHED:
      return "STOPVAL_REACHED";
    case nlopt::FTOL_REACHED:
      return "FTOL_REACHED";
    case nlopt::XTOL_REACHED:
      return "XTOL_REACHED";
    case nlopt::MAXEVAL_REACHED:
      return "MAXEVAL_REACHED";
    case nlopt::MAXTIME_REACHED:
      return "MAXTIME_REACHED";
    case nlopt::FORCED_STOP:
      return "FORCED_STOP";
    case nlopt::ROUNDOFF_LIMITED:
      return "ROUNDOFF_LIMITED";
    default:
      return "FAILURE";
  }
}

std::string PointText(const std::vector<double>& u) {
  std::string out = "[";
  for (std::size_t i = 0; i < u.size(); ++i) out += (i ? ", " : "") + HexDouble(u[i]);
  return out + "]";
}

// The objective of the search: one evaluation per call, answered from the log while it lasts.
class Tuner {
 public:
  Tuner(const TuneDefinition& tune, const TuneSettings& settings, TuneLog& log, TuneResult& result,
        const std::function<void(const TuneProgress&)>& progress)
      : tune_(tune), settings_(settings), log_(log), result_(result), progress_(progress) {
    for (const Scenario& sc : tune.training) {
      plants_.push_back(std::make_unique<Plant>(sc.plant, sc.ship, sc.disturbances));
    }
    runner_.trace_every = 0;
    runner_.cancel = settings.cancel;
    runner_.isolate = settings.isolate;
    runner_.in_process = settings.in_process;
    runner_.run_timeout_s = settings.run_timeout_s;
  }

  // Why the search must end before the next simulation, if it must.
  std::optional<TuneStop> StopBeforeSimulating() const {
    if (settings_.cancel != nullptr && settings_.cancel->load()) return TuneStop::kInterrupted;
    if (tune_.wall_time_s && SecondsSince(start_) >= *tune_.wall_time_s) return TuneStop::kWallTime;
    return std::nullopt;
  }

  // The objective at `u` for NLopt: exceptions cannot cross NLopt, so they are kept and NLopt is
  // stopped (nlopt::forced_stop); Run rethrows them. NLopt may call again before it sees the stop
  // (CRS2 does): the first error is the cause, so nothing is evaluated after it.
  static double Objective(unsigned n, const double* x, double* /*gradient*/, void* data) {
    auto* self = static_cast<Tuner*>(data);
    if (self->error_) throw nlopt::forced_stop();
    try {
      return self->Evaluate(std::vector<double>(x, x + n));
    } catch (const nlopt::forced_stop&) {
      throw;
    } catch (...) {
      self->error_ = std::current_exception();
      throw nlopt::forced_stop();
    }
  }

  // One stage: NLopt from `x0` with at most `evaluations` calls.
  void RunStage(const std::string& stage, const TuneStage& s, std::vector<double> x0,
                std::size_t evaluations) {
    TuneStageResult r{stage, s.algorithm, 0, ""};
    const std::size_t before = result_.evaluations.size();
    stage_ = stage;
    // NLopt's maxeval is not a hard cap for every algorithm (CRS2 may finish its population past
    // it): the stage ends at its budget here, whatever the algorithm.
    stage_limit_ = before + evaluations;
    stage_full_ = false;
    const auto n = static_cast<unsigned>(tune_.parameters.size());
    nlopt::srand(tune_.seed);
    nlopt::opt opt(AlgorithmNamed(s.algorithm), n);
    opt.set_lower_bounds(std::vector<double>(n, 0.0));
    opt.set_upper_bounds(std::vector<double>(n, 1.0));
    opt.set_min_objective(&Tuner::Objective, this);
    opt.set_maxeval(static_cast<int>(evaluations));
    if (stage == "global") {
      if (s.population > 0) opt.set_population(static_cast<unsigned>(s.population));
    } else {
      opt.set_xtol_abs(s.xtol);
      opt.set_initial_step(s.initial_step);
    }
    double f = 0.0;
    try {
      r.result = ResultName(opt.optimize(x0, f));
    } catch (const nlopt::forced_stop&) {
      r.result = stage_full_ ? "MAXEVAL_REACHED" : "FORCED_STOP";
    } catch (const nlopt::roundoff_limited&) {
      r.result = "ROUNDOFF_LIMITED";
    } catch (const std::runtime_error& e) {
      if (!error_)
        error_ = std::make_exception_ptr(
            std::runtime_error("NLopt " + s.algorithm + " failed: " + std::string(e.what())));
    }
    if (error_) std::rethrow_exception(error_);
    r.evaluations = result_.evaluations.size() - before;
    result_.stages.push_back(std::move(r));
  }

  // The start point, evaluation 1, outside NLopt.
  void RunStart(const std::vector<double>& u0) {
    stage_ = "start";
    stage_limit_ = 1;
    try {
      (void)Evaluate(u0);
    } catch (const nlopt::forced_stop&) {
    }
  }

  std::optional<TuneStop> stopped() const { return stopped_; }
  std::vector<double> BestPoint() const { return result_.evaluations[*result_.best].u; }

 private:
  double Evaluate(const std::vector<double>& u) {
    const std::size_t index = result_.evaluations.size() + 1;
    if (index > stage_limit_) {
      stage_full_ = true;
      throw nlopt::forced_stop();
    }
    TuneEvaluation e;
    if (index <= log_.earlier().size()) {
      const TuneEvaluation& old = log_.earlier()[index - 1];
      if (old.stage != stage_ || Bits(old.u) != Bits(u)) {
        throw InputError(log_.file().string(), "",
                         "line " + std::to_string(index + 1) + ": evaluation " +
                             std::to_string(index) + " of the log was " + old.stage + " " +
                             PointText(old.u) + ", the search now asks for " + stage_ + " " +
                             PointText(u) +
                             ": the log does not continue this search (another build of NLopt?): "
                             "use another --out, or delete the log to start over");
      }
      CheckReplayed(old);
      e = old;
      ++result_.replayed;
    } else {
      if (const auto stop = StopBeforeSimulating()) {
        stopped_ = stop;
        throw nlopt::forced_stop();
      }
      const auto started = std::chrono::steady_clock::now();
      // A point asked for again (CRS2 and ESCH start with the start point) is not simulated
      // again: the same runs give the same score.
      const auto cached = scores_.find(Bits(u));
      std::optional<TuneScore> score =
          cached != scores_.end() ? std::optional<TuneScore>(cached->second) : Simulate(u);
      const bool simulated = cached == scores_.end();
      if (!score) {
        stopped_ = TuneStop::kInterrupted;
        throw nlopt::forced_stop();
      }
      e.index = index;
      e.stage = stage_;
      e.u = u;
      e.gains = TuneGainPatch(tune_, Values(u));
      e.score = std::move(*score);
      const double best =
          result_.best ? result_.evaluations[*result_.best].score.objective_s : e.score.objective_s;
      e.best_s = std::min(best, e.score.objective_s);
      const std::string line = TuneLogLine(e);
      log_.Append(line);
      // What was written, read back: a resumed tune reads the same values.
      e = ParseTuneLogLine(line, log_.file().string(), index + 1);
      // Only what ran counts as simulated (a cached point is answered, not run).
      if (simulated) {
        ++result_.simulated;
        simulating_s_ += SecondsSince(started);
      } else {
        ++result_.cached;
      }
    }
    scores_.emplace(Bits(e.u), e.score);
    result_.evaluations.push_back(std::move(e));
    const TuneEvaluation& done = result_.evaluations.back();
    if (!result_.best ||
        done.score.objective_s < result_.evaluations[*result_.best].score.objective_s) {
      result_.best = result_.evaluations.size() - 1;
    }
    if (progress_) {
      progress_({&done, tune_.evaluations, *result_.best + 1, index <= log_.earlier().size(),
                 result_.simulated, simulating_s_});
    }
    return done.score.objective_s;
  }

  // A logged evaluation about to be replayed (its stage and point are those asked for): all but
  // its runs' metrics follows from the point and the runs, so an edited or damaged line is
  // refused here, naming its own line, not trusted into best-gains.json or into the search.
  void CheckReplayed(const TuneEvaluation& old) const {
    const std::size_t line = old.index + 1;
    const auto fail = [&](const std::string& pointer, const std::string& why) {
      return InputError(log_.file().string(), "",
                        "line " + std::to_string(line) + ": " + pointer + ": " + why +
                            ": the line was edited or damaged; use another --out, or delete the "
                            "log to start over");
    };
    const json gains = TuneGainPatch(tune_, Values(old.u));
    if (old.gains != gains) {
      throw fail("/gains",
                 old.gains.dump() + " are not the gains of the line's point, " + gains.dump());
    }
    if (old.score.runs.size() != tune_.training.size()) {
      throw fail("/runs", std::to_string(old.score.runs.size()) + " runs, the tune has " +
                              std::to_string(tune_.training.size()) + " training runs");
    }
    for (std::size_t k = 0; k < tune_.training.size(); ++k) {
      const TuneRunScore& r = old.score.runs[k];
      const Scenario& sc = tune_.training[k];
      const std::string pointer = AppendPointer("/runs", k);
      if (r.scenario != sc.name) {
        throw fail(AppendPointer(pointer, "scenario"),
                   "'" + r.scenario + "' where training run '" + sc.name + "' belongs");
      }
      if (r.status != StatusName(RunStatus::kOk) && r.status != StatusName(RunStatus::kFailed)) {
        throw fail(AppendPointer(pointer, "status"),
                   "expected 'ok' or 'failed', got '" + r.status + "'");
      }
      if (r.t_red_s.size() != sc.window_starts_s.size()) {
        throw fail(AppendPointer(pointer, "t_red_s"),
                   std::to_string(r.t_red_s.size()) + " windows, '" + sc.name + "' has " +
                       std::to_string(sc.window_starts_s.size()));
      }
    }
    const TuneScore score = ScoreRunScores(tune_.objective, tune_.training, old.score.runs);
    const std::pair<const char*, std::pair<double, double>> terms[] = {
        {"/objective_s", {old.score.objective_s, score.objective_s}},
        {"/time_s", {old.score.time_s, score.time_s}},
        {"/chattering_s", {old.score.chattering_s, score.chattering_s}},
        {"/tracking_s", {old.score.tracking_s, score.tracking_s}},
        {"/failure_s", {old.score.failure_s, score.failure_s}}};
    for (const auto& [pointer, values] : terms) {
      if (!SameBits(values.first, values.second)) {
        throw fail(pointer, FormatNumber(values.first) + " is not what the line's runs score, " +
                                FormatNumber(values.second));
      }
    }
    const double best =
        result_.best
            ? std::min(result_.evaluations[*result_.best].score.objective_s, score.objective_s)
            : score.objective_s;
    if (!SameBits(old.best_s, best)) {
      throw fail("/best_s", FormatNumber(old.best_s) +
                                " is not the best objective up to this "
                                "evaluation, " +
                                FormatNumber(best));
    }
  }

  static bool SameBits(double a, double b) {
    return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
  }

  static std::vector<std::uint64_t> Bits(const std::vector<double>& u) {
    std::vector<std::uint64_t> bits;
    for (const double v : u) bits.push_back(std::bit_cast<std::uint64_t>(v));
    return bits;
  }

  std::vector<double> Values(const std::vector<double>& u) const {
    std::vector<double> v;
    for (std::size_t j = 0; j < u.size(); ++j) v.push_back(tune_.parameters[j].ValueAt(u[j]));
    return v;
  }

  // One batch of the training runs at `u`; nullopt when it was cancelled.
  std::optional<TuneScore> Simulate(const std::vector<double>& u) {
    const json patch = TuneGainPatch(tune_, Values(u));
    std::vector<GainSet> gains;
    gains.reserve(tune_.training.size());
    for (const Scenario& sc : tune_.training) gains.push_back(LoadTuneGainSet(tune_, sc, patch));
    std::vector<RunSpec> runs;
    for (std::size_t k = 0; k < tune_.training.size(); ++k) {
      runs.push_back({&tune_.training[k], &gains[k], plants_[k].get(), tune_.law});
    }
    std::vector<RunSummary> summaries;
    const std::size_t done = SimulateRuns(
        runs, settings_.jobs, runner_,
        [&](std::size_t, FinishedRun& f) { summaries.push_back(std::move(f.summary)); });
    if (done < runs.size()) return std::nullopt;
    return ScoreTrainingRuns(tune_.objective, tune_.training, summaries);
  }

  const TuneDefinition& tune_;
  const TuneSettings& settings_;
  TuneLog& log_;
  TuneResult& result_;
  const std::function<void(const TuneProgress&)>& progress_;
  std::vector<std::unique_ptr<Plant>> plants_;
  std::map<std::vector<std::uint64_t>, TuneScore> scores_;  // by the bits of the point
  RunnerSettings runner_;
  std::string stage_;
  std::size_t stage_limit_ = 0;  // the last evaluation the running stage may ask for
  bool stage_full_ = false;      // the running stage reached it
  std::optional<TuneStop> stopped_;
  std::exception_ptr error_;
  const std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  double simulating_s_ = 0.0;
};

ordered_json EvaluationJson(const TuneEvaluation& e) {
  // The log line's own form, so the summary and the log agree.
  ordered_json j = ordered_json::parse(TuneLogLine(e));
  j.erase("best_s");
  return j;
}

std::string ParameterText(const TuneParameter& p) {
  return p.name + " in [" + FormatNumber(p.min) + ", " + FormatNumber(p.max) + "]" +
         (p.scale == TuneScale::kLog ? " log" : "");
}

std::string Description(const TuneDefinition& t, const TuneResult& r) {
  const TuneEvaluation& best = r.evaluations[*r.best];
  std::string training;
  for (std::size_t k = 0; k < t.training.size() && k < 8; ++k) {
    training += (k ? ", " : "") + t.training[k].name;
  }
  if (t.training.size() > 8) training += ", ...";
  std::string keys;
  for (const TuneParameter& p : t.parameters) keys += (keys.empty() ? "" : "; ") + ParameterText(p);
  const TuneObjective& o = t.objective;
  std::string stages;
  for (const TuneStageResult& s : r.stages) {
    stages += (stages.empty() ? "" : ", then ") + s.algorithm + " (" +
              std::to_string(s.evaluations) + ")";
  }
  return "Tuned by `cranebench tune` for " + std::string(ControlLawName(t.law)) +
         " from the gain set '" + t.gains_ref + "' on " + std::to_string(t.training.size()) +
         " training run(s) (" + training + (t.training_sweep.empty() ? "" : " of a sweep") +
         "; integrator " + (t.integrator.is_null() ? "of each scenario" : t.integrator.dump()) +
         "). Searched: " + keys + ". Objective: mean t_red(" + o.threshold_name +
         ") over every window (never or a failed run = the window's length) + " +
         FormatNumber(o.chattering_weight_s) + " s x chattering (x+y) above " +
         FormatNumber(o.chattering_limit_N_per_s) + " N/s + " + FormatNumber(o.tracking_weight_s) +
         " s x RMS tracking error after 5 s above " + FormatNumber(o.tracking_limit_m) + " m + " +
         FormatNumber(o.failure_weight_s) + " s x failed-run fraction (relative excesses, " +
         "averaged over the runs). Search: start point (1), then " +
         (stages.empty() ? std::string("nothing") : stages) + ", seed " + std::to_string(t.seed) +
         "; best objective " + FormatNumber(best.score.objective_s) + " s at evaluation " +
         std::to_string(best.index) + " of " + std::to_string(r.evaluations.size()) + " (budget " +
         std::to_string(t.evaluations) + ", stopped by " + std::string(TuneStopName(r.stop)) +
         "); start objective " + FormatNumber(r.evaluations.front().score.objective_s) +
         " s. Tune file hash " + t.hash + ".";
}

std::string SummaryText(const TuneDefinition& t, const TuneResult& r, const fs::path& out) {
  ordered_json s;
  s["cranebench_version"] = CRANEBENCH_VERSION;
  s["tune_file"] = t.file;
  s["tune_hash"] = t.hash;
  s["description"] = t.description;
  s["law"] = ControlLawName(t.law);
  s["gains"] = t.gains_ref;
  s["training"] = ordered_json::array();
  for (const Scenario& sc : t.training) s["training"].push_back(sc.name);
  s["integrator"] = t.integrator;
  s["parameters"] = t.resolved.at("parameters");
  s["objective"] = t.resolved.at("objective");
  s["search"] = t.resolved.at("search");
  s["complete"] = r.complete();
  s["stopped_by"] = TuneStopName(r.stop);
  s["budget_evaluations"] = t.evaluations;
  s["evaluations"] = r.evaluations.size();
  s["stages"] = ordered_json::array();
  for (const TuneStageResult& st : r.stages) {
    s["stages"].push_back({{"stage", st.stage},
                           {"algorithm", st.algorithm},
                           {"evaluations", st.evaluations},
                           {"result", st.result}});
  }
  s["start"] = EvaluationJson(r.evaluations.front());
  s["best"] = EvaluationJson(r.evaluations[*r.best]);
  s["best_gains_file"] = (out / "best-gains.json").string();
  s["log_file"] = (out / "tune-log.jsonl").string();
  // The only members that differ between identical tunes.
  s["timing"] = {{"wall_time_s", r.wall_s},
                 {"evaluations_simulated", r.simulated},
                 {"evaluations_cached", r.cached},
                 {"evaluations_replayed", r.replayed},
                 {"jobs", r.jobs}};
  return s.dump(2) + "\n";
}

}  // namespace

std::string_view TuneStopName(TuneStop stop) {
  switch (stop) {
    case TuneStop::kBudget:
      return "budget";
    case TuneStop::kConverged:
      return "converged";
    case TuneStop::kWallTime:
      return "wall-time";
    case TuneStop::kInterrupted:
      return "interrupted";
  }
  return "unknown";
}

bool TuneResult::best_runs_ok() const {
  if (!best) return false;
  for (const TuneRunScore& r : evaluations[*best].score.runs) {
    if (r.status != "ok") return false;
  }
  return true;
}

std::string BestGainSetText(const TuneDefinition& t, const TuneResult& r) {
  const TuneEvaluation& best = r.evaluations[*r.best];
  const GainSet gains = LoadGainSet(t.gains, {}, best.gains);
  ordered_json out;
  out["description"] = Description(t, r);
  for (const auto& [key, value] : gains.resolved.items()) {
    if (key != "description") out[key] = value;
  }
  return out.dump(2) + "\n";
}

TuneResult RunTune(const TuneDefinition& tune, const TuneSettings& settings,
                   const std::function<void(const TuneProgress&)>& progress) {
  const auto start = std::chrono::steady_clock::now();
  // The memory of the runs in flight, checked before anything is written.
  std::vector<TaskMemory> memory;
  for (const Scenario& sc : tune.training) memory.push_back(RunMemory(sc, tune.law, 0));
  CheckInFlightMemory(std::move(memory), InFlightWindow(settings.jobs, tune.training.size()), 0,
                      settings.memory_limit_bytes);

  const fs::path& out = settings.out_dir;
  const FolderLock lock(out, OutputKind::kTune, FolderLock::Mode::kFailIfHeld);
  RemoveStaleTemporaries(out);
  TuneResult result;
  result.log_file = out / "tune-log.jsonl";
  result.gains_file = out / "best-gains.json";
  result.summary_file = out / "tune.json";
  result.jobs = settings.jobs == 0 ? DefaultJobs() : settings.jobs;
  // A directory where an output belongs fails now, not after the search.
  RequireReplaceable(result.gains_file);
  RequireReplaceable(result.summary_file);
  TuneLog log(result.log_file, TuneLogHeader(tune));
  result.dropped_torn_line = log.dropped_torn_line();

  Tuner tuner(tune, settings, log, result, progress);
  std::vector<double> u0;
  for (const TuneParameter& p : tune.parameters) u0.push_back(p.UnitOf(p.start));
  tuner.RunStart(u0);
  if (!tuner.stopped() && tune.global.evaluations > 0) {
    tuner.RunStage("global", tune.global, u0, tune.global.evaluations);
  }
  const std::size_t used = result.evaluations.size();
  if (!tuner.stopped() && used < tune.evaluations) {
    tuner.RunStage("local", tune.local, tuner.BestPoint(), tune.evaluations - used);
  }
  if (tuner.stopped()) {
    result.stop = *tuner.stopped();
  } else {
    result.stop =
        result.evaluations.size() < tune.evaluations ? TuneStop::kConverged : TuneStop::kBudget;
  }
  result.wall_s = SecondsSince(start);
  if (result.evaluations.empty()) return result;  // interrupted before the first evaluation

  TemporaryOutputFile gains_file(result.gains_file), summary_file(result.summary_file);
  gains_file.Write(BestGainSetText(tune, result));
  summary_file.Write(SummaryText(tune, result, out));
  gains_file.Finish();
  summary_file.Finish();
  OutputCommit commit;
  commit.Replace(gains_file);
  commit.Replace(summary_file);
  commit.Run();
  result.committed = true;
  return result;
}

}  // namespace cranebench
