#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "cli/commands.hpp"
#include "core/error.hpp"
#include "harness/batch/sweep.hpp"

namespace cranebench {
namespace {

struct SweepOptions {
  std::string file;
  std::string integrator;
  unsigned jobs = 0;
  std::string out = "sweep-out";
  std::string shard = "0/1";
  int trace_every = 0;
  IsolationOptions isolation;
  bool quiet = false;
  bool check = false;
};

struct MergeOptions {
  std::vector<std::string> inputs;
  std::string out;
  bool allow_incomplete = false;
};

void PrintProgress(const SweepProgress& p) {
  constexpr int kWidth = 30;
  const double fraction =
      p.total > 0 ? static_cast<double>(p.done) / static_cast<double>(p.total) : 1.0;
  const int filled = static_cast<int>(fraction * kWidth);
  const double eta =
      p.done > 0 ? p.elapsed_s / static_cast<double>(p.done) * static_cast<double>(p.total - p.done)
                 : 0.0;
  std::fprintf(stderr, "\r  points %zu/%zu [%.*s%*s] elapsed %.1f s  ETA %.1f s   ", p.done,
               p.total, filled, "##############################", kWidth - filled, "", p.elapsed_s,
               eta);
  if (p.done == p.total) std::fprintf(stderr, "\n");
  std::fflush(stderr);
}

void PrintFiles(const SweepOutputs& o) {
  std::cout << "\nwrote " << o.metrics_json.string() << ", " << o.metrics_csv.string() << ", "
            << o.aggregate_json.string() << "\n";
}

int RunSweepCommand(const SweepOptions& o, const CommandContext& context) {
  const SweepDefinition sweep = LoadSweep(o.file, o.integrator);
  if (o.check) {
    const std::size_t points = ExpandSweep(sweep).size();
    std::cout << o.file << ": ok (sweep, " << points << " point" << (points == 1 ? "" : "s")
              << " on " << sweep.bases.size() << " base" << (sweep.bases.size() == 1 ? "" : "s")
              << ")\n";
    return kExitOk;
  }
  SweepSettings settings;
  settings.jobs = o.jobs;
  settings.out_dir = o.out;
  settings.shard = ParseShard(o.shard);
  settings.trace_every = o.trace_every;
  settings.cancel = context.interrupted;
  settings.isolate = o.isolation.isolate;
  settings.in_process = o.isolation.in_process;
  settings.run_timeout_s = o.isolation.run_timeout_s;
  const bool tty = isatty(STDERR_FILENO) == 1 && !o.quiet;
  const SweepResult r = RunSweep(sweep, settings, tty ? PrintProgress : nullptr);
  std::cout << r.outputs.table;
  PrintFiles(r.outputs);
  if (r.runs_run > 0) {
    std::printf("throughput: %zu runs (%zu points) in %.2f s on %u job%s = %.2f runs/s", r.runs_run,
                r.points_run, r.run_wall_s, r.jobs, r.jobs == 1 ? "" : "s", r.runs_per_second());
  } else {
    std::printf("throughput: no run needed");
  }
  std::printf("; %zu point%s resumed from %s/points\n", r.points_resumed,
              r.points_resumed == 1 ? "" : "s", o.out.c_str());
  std::printf("integrator: %s, %s\n",
              sweep.integrator.is_null() ? "of each base" : sweep.integrator.dump().c_str(),
              sweep.integrator_note.c_str());
  std::fflush(stdout);
  if (r.interrupted) {
    std::cerr << "\ncranebench: interrupted: " << r.outputs.points_finished << " of "
              << r.outputs.points_expected << " points finished and kept in " << o.out
              << "/points; the same command resumes\n";
    return kExitInterrupted;
  }
  return r.outputs.failed_runs == 0 ? kExitOk : kExitRunFailed;
}

int RunMergeCommand(const MergeOptions& o) {
  std::vector<std::filesystem::path> inputs(o.inputs.begin(), o.inputs.end());
  const SweepOutputs out = MergeSweeps(inputs, o.out, o.allow_incomplete);
  std::cout << out.table;
  PrintFiles(out);
  std::cout << "merged " << out.points_finished << " of " << out.points_expected << " points from "
            << inputs.size() << " director" << (inputs.size() == 1 ? "y" : "ies") << " into "
            << o.out << "\n";
  return out.failed_runs == 0 ? kExitOk : kExitRunFailed;
}

}  // namespace

Command AddSweepCommand(CLI::App& app) {
  auto o = std::make_shared<SweepOptions>();
  CLI::App* sweep = app.add_subcommand(
      "sweep",
      "Run a parameter sweep (grid / Monte-Carlo axes by JSON pointer); resumable, "
      "shardable");
  sweep->add_option("sweep", o->file, "Sweep file (scenarios/sweeps/*.json)")->required();
  sweep->add_option("--jobs,-j", o->jobs, "Parallel points (default: hardware threads)");
  sweep->add_option("--out,-o", o->out,
                    "Output directory; an interrupted sweep resumes in it (default: sweep-out)");
  sweep->add_option("--shard", o->shard,
                    "Run the points with index mod N == K only (K/N, default 0/1); combine the "
                    "shards' directories with `cranebench merge`");
  sweep
      ->add_option("--trace-every", o->trace_every,
                   "Also write traces (every N-th sample) per point under DIR/traces "
                   "(default 0: metrics only)")
      ->check(CLI::Range(0, 1000000));
  AddIntegratorOption(sweep, &o->integrator, "the sweep file's integrator");
  AddIsolationOptions(sweep, &o->isolation);
  sweep->add_flag("--quiet,-q", o->quiet, "No progress bar");
  sweep->add_flag("--check", o->check,
                  "Load and check the sweep file (every base, axis and grid value) without "
                  "running it, and print its number of points");
  sweep->footer(
      "Examples:\n"
      "  cranebench sweep scenarios/sweeps/payload-rope.json --jobs 2 --out out/payload-rope\n"
      "  cranebench sweep scenarios/sweeps/payload-rope.json --shard 1/3 --out out/shard-1\n"
      "  cranebench sweep my-sweep.json --check              # the points, no runs\n"
      "See scenarios/sweeps/README.md for the file format and cluster recipes.");
  return {sweep, [o](const CommandContext& context) { return RunSweepCommand(*o, context); }};
}

Command AddMergeCommand(CLI::App& app) {
  auto o = std::make_shared<MergeOptions>();
  CLI::App* merge = app.add_subcommand(
      "merge", "Combine the output directories of sweep shards into the unsharded sweep's outputs");
  merge->add_option("dirs", o->inputs, "Shard output directories (of one sweep)")->required();
  merge->add_option("--out,-o", o->out, "Output directory (may be one of the inputs)")->required();
  merge->add_flag("--allow-incomplete", o->allow_incomplete,
                  "Write the outputs even when points are missing (marked incomplete)");
  merge->footer(
      "Examples:\n"
      "  cranebench merge out/shard-0 out/shard-1 out/shard-2 --out out/payload-rope\n"
      "  cranebench merge out/shard-0 out/shard-1 --out out/partial --allow-incomplete");
  return {merge, [o](const CommandContext&) { return RunMergeCommand(*o); }};
}

}  // namespace cranebench
