// `cranebench tune`: search a law's gains within bounds (harness/tune/tune.hpp).
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <iostream>
#include <memory>
#include <string>

#include "cli/commands.hpp"
#include "core/format.hpp"
#include "harness/tune/tune.hpp"

namespace cranebench {
namespace {

struct TuneOptions {
  std::string file;
  std::string integrator;
  unsigned jobs = 0;
  std::string out = "tune-out";
  bool check = false;
  IsolationOptions isolation;
  bool quiet = false;
};

std::string Duration(double seconds) {
  char buffer[32];
  const long s = std::lround(std::max(seconds, 0.0));
  if (s >= 3600) {
    std::snprintf(buffer, sizeof buffer, "%ldh%02ldm", s / 3600, s / 60 % 60);
  } else if (s >= 60) {
    std::snprintf(buffer, sizeof buffer, "%ldm%02lds", s / 60, s % 60);
  } else {
    std::snprintf(buffer, sizeof buffer, "%lds", s);
  }
  return buffer;
}

std::string IntegratorText(const TuneDefinition& t) {
  return (t.integrator.is_null() ? std::string("of each scenario") : t.integrator.dump()) + ", " +
         t.integrator_note;
}

// On a terminal one line, rewritten per evaluation; elsewhere (a log file) a line when the best
// improves and every 10 % of the budget, so a long tune leaves a readable trail.
class TuneProgressPrinter {
 public:
  explicit TuneProgressPrinter(bool tty) : tty_(tty) {}

  void operator()(const TuneProgress& p) {
    const TuneEvaluation& e = *p.evaluation;
    if (p.replayed) {
      ++replayed_;
      return;
    }
    if (replayed_ > 0 && !said_replayed_) {
      std::fprintf(stderr, "  %zu evaluation(s) replayed from the log\n", replayed_);
      said_replayed_ = true;
    }
    const double per_evaluation =
        p.simulated > 0 ? p.simulating_s / static_cast<double>(p.simulated) : 0.0;
    const double eta = per_evaluation * static_cast<double>(p.budget - e.index);
    char line[256];
    std::snprintf(line, sizeof line,
                  "  evaluation %zu/%zu %-6s objective %.4f s  best %.4f s (#%zu)  %.2f s/eval  "
                  "ETA %s",
                  e.index, p.budget, e.stage.c_str(), e.score.objective_s, e.best_s, p.best_index,
                  per_evaluation, Duration(eta).c_str());
    if (tty_) {
      std::fprintf(stderr, "\r%s   ", line);
      if (e.index == p.budget) std::fprintf(stderr, "\n");
    } else if (e.best_s < last_best_ || e.index * 10 / p.budget != last_decile_ ||
               e.index == p.budget) {
      std::fprintf(stderr, "%s\n", line);
    }
    last_best_ = e.best_s;
    last_decile_ = e.index * 10 / p.budget;
    std::fflush(stderr);
  }

 private:
  bool tty_;
  std::size_t replayed_ = 0;
  bool said_replayed_ = false;
  double last_best_ = INFINITY;
  std::size_t last_decile_ = 0;
};

std::string Cell(const std::optional<double>& v, const char* format, const char* none = "-") {
  if (!v) return none;
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, format, *v);
  return buffer;
}

void PrintPlan(const TuneDefinition& t) {
  std::cout << "tune " << t.file << ": " << ControlLawName(t.law) << " from gain set '"
            << t.gains_ref << "', " << t.training.size() << " training run(s)"
            << (t.training_sweep.empty() ? "" : " (the points of " + t.training_sweep + ")") << ", "
            << t.parameters.size() << " parameter(s), budget " << t.evaluations
            << " evaluations (start 1, " << t.global.algorithm << " " << t.global.evaluations
            << ", " << t.local.algorithm << " the rest), seed " << t.seed << "\n";
  for (const TuneParameter& p : t.parameters) {
    std::cout << "  " << p.name << " in [" << FormatNumber(p.min) << ", " << FormatNumber(p.max)
              << "] " << (p.scale == TuneScale::kLog ? "log" : "linear") << ", start "
              << FormatNumber(p.start) << "\n";
  }
  std::cout << "  integrator: " << IntegratorText(t) << "\n";
}

void PrintResult(const TuneDefinition& t, const TuneResult& r, const std::string& out) {
  const TuneEvaluation& best = r.evaluations[*r.best];
  const TuneScore& s = best.score;
  std::printf(
      "\nbest objective %.6g s at evaluation %zu (%s) of %zu (start %.6g s); stopped by "
      "%s\n",
      s.objective_s, best.index, best.stage.c_str(), r.evaluations.size(),
      r.evaluations.front().score.objective_s, std::string(TuneStopName(r.stop)).c_str());
  std::printf("  = t_red %.6g s + chattering %.6g s + tracking %.6g s + failures %.6g s\n",
              s.time_s, s.chattering_s, s.tracking_s, s.failure_s);
  for (const auto& [key, value] : best.gains.items()) {
    std::cout << "  " << key << " = " << value.dump() << "\n";
  }
  std::printf("\n%-28s %-7s %-22s %-16s %-14s %s\n", "training run", "status", "t_red [s]",
              "chattering [N/s]", "tracking [m]", "max |u| [N]");
  for (const TuneRunScore& run : s.runs) {
    std::string t_red;
    for (const auto& w : run.t_red_s)
      t_red += (t_red.empty() ? "" : " / ") + Cell(w, "%.3f", "never");
    std::printf("%-28s %-7s %-22s %-16s %-14s %s\n", run.scenario.c_str(), run.status.c_str(),
                t_red.c_str(), Cell(run.chattering_N_per_s, "%.1f").c_str(),
                Cell(run.tracking_error_m, "%.3g").c_str(), Cell(run.max_abs_u_N, "%.1f").c_str());
  }
  // Simulated evaluations only: a point asked for again is answered without running it.
  const std::string cached =
      r.cached == 0 ? "" : ", " + std::to_string(r.cached) + " repeated point(s) not run again";
  std::printf(
      "\nwrote %s, %s; log %s (%zu evaluation(s): %zu replayed, %zu run in %.1f s on %u "
      "job%s%s)\n",
      r.gains_file.c_str(), r.summary_file.c_str(), r.log_file.c_str(), r.evaluations.size(),
      r.replayed, r.simulated, r.wall_s, r.jobs, r.jobs == 1 ? "" : "s", cached.c_str());
  std::printf("integrator: %s\n", IntegratorText(t).c_str());
  std::printf("convergence figure: /usr/bin/python3 tools/plot_tune.py %s\n", out.c_str());
  std::fflush(stdout);
}

int RunTuneCommand(const TuneOptions& o, const CommandContext& context) {
  const TuneDefinition tune = LoadTune(o.file, o.integrator);
  if (o.check) {
    PrintPlan(tune);
    return kExitOk;
  }
  if (!o.quiet) {
    std::fprintf(stderr,
                 "tune: %s, %zu parameter(s), %zu training run(s) per evaluation; "
                 "integrator %s\n",
                 std::string(ControlLawName(tune.law)).c_str(), tune.parameters.size(),
                 tune.training.size(), IntegratorText(tune).c_str());
  }
  TuneSettings settings;
  settings.jobs = o.jobs;
  settings.out_dir = o.out;
  settings.cancel = context.interrupted;
  settings.isolate = o.isolation.isolate;
  settings.in_process = o.isolation.in_process;
  settings.run_timeout_s = o.isolation.run_timeout_s;
  TuneProgressPrinter printer(isatty(STDERR_FILENO) == 1);
  std::function<void(const TuneProgress&)> progress;
  if (!o.quiet) progress = std::ref(printer);
  const TuneResult r = RunTune(tune, settings, progress);
  if (r.dropped_torn_line) {
    std::cerr << "cranebench: the last line of " << r.log_file.string()
              << " was cut short (a crash while it was written): dropped, that evaluation runs "
                 "again\n";
  }
  if (!r.committed) {
    std::cerr << "\ncranebench: interrupted before the first evaluation finished: nothing written "
                 "but the log's first line\n";
    return kExitInterrupted;
  }
  PrintResult(tune, r, o.out);
  if (r.stop == TuneStop::kInterrupted) {
    std::cerr << "\ncranebench: interrupted: " << r.evaluations.size() << " evaluation(s) kept in "
              << r.log_file.string() << ", the best so far in " << r.gains_file.string()
              << "; the same command resumes\n";
    return kExitInterrupted;
  }
  if (r.stop == TuneStop::kWallTime) {
    std::cerr << "cranebench: the wall-time budget ended the tune after " << r.evaluations.size()
              << " of " << tune.evaluations << " evaluations; the same command goes on\n";
  }
  return r.best_runs_ok() ? kExitOk : kExitRunFailed;
}

}  // namespace

Command AddTuneCommand(CLI::App& app) {
  auto o = std::make_shared<TuneOptions>();
  CLI::App* tune = app.add_subcommand(
      "tune",
      "Search a law's gains within bounds (NLopt: a global stage, then a local one) on training "
      "scenarios; resumable");
  tune->add_option("tune", o->file, "Tune file (scenarios/tune/*.json)")->required();
  tune->add_option("--jobs,-j", o->jobs,
                   "Parallel training runs per evaluation (default: hardware threads); the "
                   "result does not depend on it");
  tune->add_option("--out,-o", o->out,
                   "Output directory: tune-log.jsonl, best-gains.json, tune.json; an interrupted "
                   "tune resumes in it (default: tune-out)");
  tune->add_flag("--check", o->check,
                 "Load and check the tune file and its training scenarios, print the search "
                 "plan, run nothing");
  AddIntegratorOption(tune, &o->integrator, "the tune file's integrator");
  AddIsolationOptions(tune, &o->isolation);
  tune->add_flag("--quiet,-q", o->quiet, "No progress on stderr");
  tune->footer(
      "Examples:\n"
      "  cranebench tune scenarios/tune/ngo-hong-smc.json --jobs 2 --out out/tune-smc\n"
      "  cranebench tune my-tune.json --check              # the plan, no runs\n"
      "  cranebench run harsh --controllers ngo-hong-smc --gains out/tune-smc/best-gains.json\n"
      "  /usr/bin/python3 tools/plot_tune.py out/tune-smc    # convergence.png\n"
      "Ctrl-C ends the tune after dropping the evaluation in flight, writes the best so far and\n"
      "exits 130; the same command resumes from the log. Exit 1: a training run of the best gain\n"
      "set failed. File format: scenarios/README.md, \"Tune files\"; objective: docs/tuning.md.");
  return {tune, [o](const CommandContext& context) { return RunTuneCommand(*o, context); }};
}

}  // namespace cranebench
