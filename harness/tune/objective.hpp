// The objective of `cranebench tune` (docs/tuning.md): one number, in seconds, from the metrics
// the training runs already compute (core/metrics.hpp). For R training runs r with windows i of
// nominal length L_ri (from the window start to the next one, the last to the end of the run):
//
//   T_ri   = t_red(A) of window i of run r     (A: the tune file's threshold, default 0.02 rad)
//          = L_ri  when t_red is null ("never") or the run failed
//   J_time = Σ_r Σ_i T_ri / Σ_r (number of windows of r)               mean over every window
//   C_r    = chattering_ux + chattering_uy of run r      [N/s]  (total variation of u per second)
//   E_r    = rms_tracking_error_after_5s_m of run r      [m]
//   J      = J_time
//          + w_C · (1/R) Σ_{r ok} max(0, C_r / C_lim − 1)    chattering above its limit
//          + w_E · (1/R) Σ_{r ok} max(0, E_r / E_lim − 1)    tracking error above its limit
//          + w_F · (number of failed runs) / R                failed runs (solver error,
//          divergence)
//
// with the limits C_lim, E_lim and the weights w_C, w_E, w_F [s] of the tune file (TuneObjective).
// A failed run earns no credit for any window and pays w_F; its chattering and tracking error (up
// to the failure) are not scored. A null chattering or tracking metric (a run too short to have
// one) scores 0. A weight of 0 is no penalty, whatever the excess. Sums run in task order, so J
// does not depend on the number of workers.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "output/run_outputs.hpp"
#include "scenarios/reader/tune_file.hpp"

namespace cranebench {

// What the objective saw of one training run.
struct TuneRunScore {
  std::string scenario;
  std::string status;                          // "ok" / "failed"
  std::string reason;                          // of a failure, else empty
  std::vector<std::optional<double>> t_red_s;  // per window; null: never (or the run failed)
  std::optional<double> chattering_N_per_s;    // C_r
  std::optional<double> tracking_error_m;      // E_r
  std::optional<double> max_abs_u_N;           // max of max |u_x|, max |u_y|
};

struct TuneScore {
  double objective_s = 0.0;                                      // J
  double time_s = 0.0;                                           // J_time
  double chattering_s = 0.0, tracking_s = 0.0, failure_s = 0.0;  // the three penalties
  std::vector<TuneRunScore> runs;                                // in task order
};

// J of one evaluation: `runs[k]` is the run of `training[k]` (the same order).
TuneScore ScoreTrainingRuns(const TuneObjective& objective, const std::vector<Scenario>& training,
                            const std::vector<RunSummary>& runs);

// J from what the objective saw of each run (ScoreTrainingRuns's TuneScore::runs, or a log line's):
// the same sums in the same order, so the same bits; a resumed tune checks each logged objective
// against it. `runs[k]` is of `training[k]`, with one t_red_s per window of it.
TuneScore ScoreRunScores(const TuneObjective& objective, const std::vector<Scenario>& training,
                         std::vector<TuneRunScore> runs);

}  // namespace cranebench
