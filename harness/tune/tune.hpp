// `cranebench tune`: derivative-free search of a law's gains within bounds (a tune file,
// scenarios/reader/tune_file.hpp) on Debian's NLopt. Each evaluation of the objective
// (harness/tune/objective.hpp) is one batch of the training runs at a point of the search, on the
// batch's worker pool (harness/batch/batch.hpp SimulateRuns, no outputs), so its value does not
// depend on --jobs.
//
// The search, on the unit cube of the parameters (TuneParameter::ValueAt):
//   1. the start point (the starting gain set, or each key's "start"): evaluation 1;
//   2. the global stage: NLopt's global algorithm (default GN_CRS2_LM), its evaluations from the
//      budget, seeded by nlopt::srand(seed) right before it, started at the start point;
//   3. the local stage: NLopt's local algorithm (default LN_BOBYQA) from the best point so far,
//      with the rest of the budget, xtol_abs and initial_step on the unit cube, nlopt::srand(seed)
//      again. It may stop before the budget (xtol reached): the tune is then complete too.
// With the seed fixed, NLopt asks for the same points in the same order for the same answers, so
// the same tune file gives the same gains on any number of workers.
//
// The log (harness/tune/tune_log.hpp) holds every evaluation. Rerunning the same command in the
// same --out replays it: NLopt asks again for the same points, each answered from the log after
// checking it is the same point bit for bit (a mismatch is an InputError: the log does not
// continue this search), then the search goes on where the log ends. The result is exactly that of
// an uninterrupted run. What else a line holds follows from its point and its runs' metrics, and
// is checked as it is replayed: its gains are the point's (TuneGainPatch), its objective and terms
// what its runs score (ScoreRunScores, bit for bit), its best_s the best so far; an edited line is
// an InputError naming the log, the line and the member, before anything is written.
//
// Stops: the budget; the wall-time budget of the tune file (per invocation: the log resumes it);
// the cancel flag (SIGINT): the evaluation in flight is dropped (its runs stop within ~1000
// samples) and the tune ends. In every case the outputs are written from the finished evaluations.
//
// Outputs in --out, locked for the whole tune (folder_lock.hpp):
//   tune-log.jsonl   the log, appended per evaluation;
//   best-gains.json  the best gain set, a gain-set file for `cranebench run --gains`: the starting
//                    gain set resolved, with the tuned values, and a description of how it was made
//                    (law, training set, objective, evaluations, seed; no date);
//   tune.json        the summary: the definition, how the search ended, the best point with its
//                    objective terms and per-run metrics, the start point's, wall time.
// best-gains.json and tune.json are written complete under temporary names and put in place
// together (output_commit.hpp); tools/plot_tune.py draws the convergence figure from the log.
#pragma once

#include <atomic>
#include <cstddef>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "harness/tune/tune_log.hpp"
#include "scenarios/reader/tune_file.hpp"

namespace cranebench {

struct TuneSettings {
  unsigned jobs = 0;  // 0: hardware threads
  std::filesystem::path out_dir = "tune-out";
  // Set from a signal handler: the evaluation in flight is dropped, the tune ends.
  const std::atomic<bool>* cancel = nullptr;
  // Refuse the tune when the estimated memory of its in-flight training runs exceeds this.
  std::size_t memory_limit_bytes = std::size_t{8} << 30;
  // Each training run in a worker process, and a time limit per run (> 0; implies isolate): see
  // harness/batch/runner.hpp RunnerSettings and harness/batch/isolated_run.hpp. A run that
  // crashes or times out is a failed run, scored as one.
  bool isolate = false;
  bool in_process = false;  // --no-isolate: loaded laws too run in this process
  double run_timeout_s = 0.0;
};

struct TuneProgress {
  const TuneEvaluation* evaluation = nullptr;  // the one just finished (or replayed)
  std::size_t budget = 0;
  std::size_t best_index = 0;  // evaluation number of the best so far
  bool replayed = false;       // answered from the log
  std::size_t simulated = 0;   // evaluations simulated by this invocation so far
  double simulating_s = 0.0;   // their wall time
};

enum class TuneStop { kBudget, kConverged, kWallTime, kInterrupted };
std::string_view TuneStopName(TuneStop stop);  // "budget", "converged", "wall-time", "interrupted"

struct TuneStageResult {
  std::string stage, algorithm;
  std::size_t evaluations = 0;  // asked for by this stage (replayed ones included)
  std::string result;           // NLopt's: "MAXEVAL_REACHED", "XTOL_REACHED", "FORCED_STOP", ...
};

struct TuneResult {
  std::vector<TuneEvaluation> evaluations;  // every finished one, replayed ones included
  std::optional<std::size_t> best;          // into evaluations (the lowest objective, first wins)
  std::vector<TuneStageResult> stages;
  TuneStop stop = TuneStop::kBudget;
  // Evaluations answered from the log, run, and answered from an earlier evaluation of the same
  // point in this invocation (CRS2 and ESCH ask for the start point again): they add up to
  // evaluations.size().
  std::size_t replayed = 0, simulated = 0, cached = 0;
  bool dropped_torn_line = false;  // the log's last line was cut short and was dropped
  double wall_s = 0.0;
  unsigned jobs = 1;
  std::filesystem::path log_file, gains_file, summary_file;
  bool committed = false;  // best-gains.json and tune.json written (some evaluation finished)
  bool complete() const { return stop == TuneStop::kBudget || stop == TuneStop::kConverged; }
  // The best point's runs all ok.
  bool best_runs_ok() const;
};

// Runs (or resumes) the tune. Throws InputError (a log of another tune, a log that does not
// continue this search) and OutputError.
TuneResult RunTune(const TuneDefinition& tune, const TuneSettings& settings,
                   const std::function<void(const TuneProgress&)>& progress = nullptr);

// The text of best-gains.json for the best evaluation of `result`.
std::string BestGainSetText(const TuneDefinition& tune, const TuneResult& result);

}  // namespace cranebench
