#include "harness/batch/sweep.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <memory>
#include <optional>
#include <system_error>
#include <utility>

#include "core/clock.hpp"
#include "core/error.hpp"
#include "core/parallel.hpp"
#include "harness/batch/runner.hpp"
#include "json/json_document.hpp"
#include "json/json_text.hpp"
#include "output/atomic_file.hpp"
#include "output/folder_lock.hpp"
#include "output/h5_writer.hpp"
#include "output/output_commit.hpp"

namespace cranebench {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Everything checkable is checked before anything is written: every point of the shard loads
// (its Monte-Carlo draws included), and the memory of the in-flight window fits. The tasks load
// the scenarios again rather than holding every point's for the whole sweep (loading costs ~1 ms,
// a run ~100×).
void CheckShardPoints(const SweepDefinition& sweep, const std::vector<SweepPoint>& points,
                      const SweepSettings& settings) {
  std::vector<TaskMemory> memory;
  for (const SweepPoint& p : points) {
    if (!settings.shard.Contains(p.index)) continue;
    const SweepBase& base = sweep.bases[p.base];
    try {
      const Scenario sc = LoadPointScenario(sweep, base, p.overrides);
      TaskMemory m{0, 0, sc.file};
      for (ControlLaw law : base.controllers) {
        const TaskMemory run = RunMemory(sc, law, settings.trace_every);
        m.bytes += run.bytes;
        m.samples = std::max(m.samples, run.samples);
      }
      memory.push_back(m);
    } catch (const InputError& e) {
      std::string values;
      for (std::size_t a = 0; a < sweep.axes.size(); ++a) {
        values += (a ? ", " : "") + sweep.axes[a].name + " = " + p.values[a].dump();
      }
      throw InputError(sweep.file, "/axes",
                       "point " + p.name + " (base '" + base.name + "', " + values +
                           "): " + OverrideErrorText(e, p.overrides));
    }
  }
  const std::size_t window = InFlightWindow(settings.jobs, memory.size());
  CheckInFlightMemory(std::move(memory), window, settings.trace_every, settings.memory_limit_bytes);
}

// A point in flight: its lock, its scenario, gain set and plant (the runs point into them) and
// its runs.
struct PointRuns {
  std::unique_ptr<PointLock> lock;  // null: another process runs (or ran) this point
  std::unique_ptr<Scenario> scenario;
  std::unique_ptr<GainSet> gains;
  std::unique_ptr<Plant> plant;
  std::vector<RunSpec> specs;
  std::vector<FinishedRun> runs;
  bool cancelled() const {
    for (const FinishedRun& f : runs) {
      if (f.summary.outcome.status == RunStatus::kCancelled) return true;
    }
    return false;
  }
};

// On a worker: the point's runs, one after the other. Two invocations in one folder share the
// work: a point another one holds is skipped (no lock, no runs).
PointRuns RunPoint(const SweepDefinition& sweep, const SweepPoint& p, const fs::path& out,
                   const RunnerSettings& runner) {
  PointRuns pr;
  pr.lock = PointLock::TryAcquire(PointFile(out, p.name));
  if (!pr.lock) return pr;
  const SweepBase& base = sweep.bases[p.base];
  pr.scenario = std::make_unique<Scenario>(LoadScenario(base.path, p.overrides));
  pr.scenario->name = base.name + "." + p.name;
  pr.gains = std::make_unique<GainSet>(LoadGainSet(*pr.scenario, sweep.gains));
  pr.plant =
      std::make_unique<Plant>(pr.scenario->plant, pr.scenario->ship, pr.scenario->disturbances);
  for (ControlLaw law : base.controllers) {
    pr.specs.push_back({pr.scenario.get(), pr.gains.get(), pr.plant.get(), law});
    pr.runs.push_back(SimulateRun(pr.specs.back(), runner));
  }
  return pr;
}

// In point order, one at a time: the point's traces first (with --trace-every N > 0), then the
// point file that says the point is there. Returns the point as read back from that text.
PointRecord StorePoint(const SweepDefinition& sweep, const SweepPoint& p, const PlannedPoint& plan,
                       const fs::path& out, int trace_every, const PointRuns& pr) {
  std::vector<RunSummary> summaries;
  for (const FinishedRun& f : pr.runs) summaries.push_back(f.summary);
  if (trace_every > 0) {
    RunOutputWriter writer(out / "traces" / p.name, true, /*lock=*/false);
    for (std::size_t k = 0; k < pr.runs.size(); ++k) {
      writer.Write(*pr.scenario, *pr.gains, pr.specs[k].law, pr.runs[k].summary, pr.runs[k].trace);
    }
    writer.Commit(summaries);
  }
  const std::string text = PointFileText(p, sweep.bases[p.base].name, summaries);
  const fs::path file = PointFile(out, p.name);
  PointRecord record = ParsePointRecord(text, file.string(), plan);
  WriteFileAtomically(file, text);
  return record;
}

// A point an earlier (or a concurrent) invocation finished: its point file, read back and checked
// against the plan; nullopt when there is none yet.
std::optional<PointRecord> ReadFinishedPoint(const fs::path& out, const PlannedPoint& planned) {
  const fs::path file = PointFile(out, planned.name);
  std::error_code ec;
  if (!fs::exists(file, ec)) return std::nullopt;
  return ParsePointRecord(ReadUserFile(file, kMaxJsonFileBytes), file.string(), planned);
}

// The sweep's folder before any point runs: stale temporaries gone, the plan written (or checked
// against the one there: shards may share a folder, one at a time under the lock), points/ made.
void PrepareSweepFolder(const fs::path& out, const std::string& plan_text,
                        const std::string& sweep_file, const std::atomic<bool>* cancel) {
  const FolderLock lock(out, OutputKind::kSweep, FolderLock::Mode::kWait, cancel);
  RemoveStaleTemporaries(out);
  WriteOrCheckPlan(out, plan_text, "'" + sweep_file + "'");
  CreateOutputDirectory(out / "points");
  RemoveStaleTemporaries(out / "points");
}

}  // namespace

SweepResult RunSweep(const SweepDefinition& sweep, const SweepSettings& settings,
                     const std::function<void(const SweepProgress&)>& progress) {
  const std::vector<SweepPoint> points = ExpandSweep(sweep);
  CheckShardPoints(sweep, points, settings);
  const std::string plan_text = MakePlan(sweep, points, settings.trace_every).dump(2) + "\n";
  const json plan = json::parse(plan_text);
  const std::vector<PlannedPoint> planned = PlannedPoints(plan);
  const fs::path& out = settings.out_dir;
  PrepareSweepFolder(out, plan_text, sweep.file, settings.cancel);

  // The shard's points: finished ones are read back (and checked), the others run.
  SweepResult result;
  std::vector<std::optional<PointRecord>> records(points.size());
  std::vector<std::size_t> pending;
  std::size_t expected = 0;
  const auto read_back = [&](const SweepPoint& p) {
    records[p.index] = ReadFinishedPoint(out, planned[p.index]);
    return records[p.index].has_value();
  };
  for (const SweepPoint& p : points) {
    if (!settings.shard.Contains(p.index)) continue;
    ++expected;
    if (read_back(p)) {
      ++result.points_resumed;
    } else {
      pending.push_back(p.index);
    }
  }
  if (settings.trace_every > 0) CreateOutputDirectory(out / "traces");

  OrderedRunOptions schedule;
  schedule.max_in_flight = InFlightWindow(settings.jobs, pending.size());
  schedule.stop = [&] { return settings.cancel != nullptr && settings.cancel->load(); };
  RunnerSettings runner;
  runner.trace_every = settings.trace_every;
  runner.cancel = settings.cancel;
  runner.isolate = settings.isolate;
  runner.in_process = settings.in_process;
  runner.run_timeout_s = settings.run_timeout_s;
  runner.sample_hook = settings.sample_hook_for_tests;
  const auto start = std::chrono::steady_clock::now();
  std::vector<PointRuns> in_flight(pending.size());
  bool cancelled = false;
  RunOrdered(
      pending.size(), settings.jobs,
      [&](std::size_t i) { in_flight[i] = RunPoint(sweep, points[pending[i]], out, runner); },
      [&](std::size_t i) {
        // An unfinished point (a run cancelled) is absent, as if it never started, and so is
        // every point after it: the outputs hold a prefix. A point another invocation holds is
        // read back at the end, if it finished it.
        const PointRuns pr = std::move(in_flight[i]);
        if (!pr.lock) return;
        cancelled = cancelled || pr.cancelled();
        if (cancelled) return;
        const SweepPoint& p = points[pending[i]];
        records[p.index] = StorePoint(sweep, p, planned[p.index], out, settings.trace_every, pr);
        ++result.points_run;
        result.runs_run += pr.runs.size();
        if (progress) progress({result.points_run, pending.size(), SecondsSince(start)});
      },
      schedule);
  result.run_wall_s = SecondsSince(start);
  result.jobs = settings.jobs == 0 ? DefaultJobs() : settings.jobs;
  std::size_t finished = 0;
  for (std::size_t i : pending) {
    if (!records[i]) (void)read_back(points[i]);  // finished by another invocation meanwhile
    finished += records[i] ? 1 : 0;
  }
  // Unfinished points are interrupted ones, or points another invocation is still running.
  result.interrupted =
      settings.cancel != nullptr && settings.cancel->load() && finished < pending.size();

  std::vector<const PointRecord*> present;
  for (const auto& r : records) {
    if (r) present.push_back(&*r);
  }
  const FolderLock lock(out, OutputKind::kSweep, FolderLock::Mode::kWait, settings.cancel);
  result.outputs = WriteOutputs(out, plan, settings.shard, expected, present);
  return result;
}

namespace {

// The merge's inputs: the plan every input folder holds (they must be one sweep's), its text as
// read from the first, and its points.
struct MergePlan {
  std::string text;
  json plan;
  std::vector<PlannedPoint> planned;
};

MergePlan ReadMergePlan(const std::vector<fs::path>& inputs) {
  if (inputs.empty()) throw InputError("merge", "", "no input directory given");
  std::vector<std::string> plan_texts;
  for (const fs::path& in : inputs) {
    const fs::path file = in / "sweep.json";
    std::error_code ec;
    if (!fs::exists(file, ec)) {
      throw InputError(file.string(), "",
                       "not a sweep output directory (no sweep.json; was it written by "
                       "`cranebench sweep --out`?)");
    }
    plan_texts.push_back(ReadUserFile(file, kMaxJsonFileBytes));
  }
  MergePlan out;
  out.text = plan_texts[0];
  out.plan = ParseJson(plan_texts[0], (inputs[0] / "sweep.json").string());
  for (std::size_t i = 1; i < inputs.size(); ++i) {
    const std::string file = (inputs[i] / "sweep.json").string();
    const json other = ParseJson(plan_texts[i], file);
    if (other != out.plan) {
      throw InputError(file, FirstDifference(other, out.plan),
                       "a different sweep than '" + inputs[0].string() +
                           "' (it differs here): only shards of one sweep merge");
    }
  }
  try {
    out.planned = PlannedPoints(out.plan);
    for (const char* key : {"cranebench_version", "description", "axes"}) (void)out.plan.at(key);
    for (const json& axis : out.plan.at("axes")) (void)axis.at("name").get<std::string>();
  } catch (const json::exception& e) {
    throw InputError((inputs[0] / "sweep.json").string(), "",
                     std::string("not a sweep plan written by cranebench: ") + e.what());
  } catch (const PlanError& e) {
    throw InputError((inputs[0] / "sweep.json").string(), e.pointer,
                     "not a sweep plan written by cranebench: " + e.reason);
  }
  return out;
}

// Each planned point's record from the first input holding it (`source`: which input); the same
// point in two inputs must agree but for wall time.
struct GatheredPoints {
  std::vector<std::optional<PointRecord>> records;
  std::vector<std::size_t> source;
};

GatheredPoints GatherPoints(const std::vector<fs::path>& inputs,
                            const std::vector<PlannedPoint>& planned) {
  GatheredPoints out{std::vector<std::optional<PointRecord>>(planned.size()),
                     std::vector<std::size_t>(planned.size(), 0)};
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    for (const PlannedPoint& p : planned) {
      const fs::path file = PointFile(inputs[i], p.name);
      std::error_code ec;
      if (!fs::exists(file, ec)) continue;
      PointRecord rec = ParsePointRecord(ReadUserFile(file, kMaxJsonFileBytes), file.string(), p);
      if (out.records[p.index]) {
        if (RunsWithoutTiming(*out.records[p.index]) != RunsWithoutTiming(rec)) {
          throw InputError(file.string(), "/runs",
                           "point " + p.name + " differs from the one in '" +
                               inputs[out.source[p.index]].string() +
                               "' (other than wall time): the shards are not of one build");
        }
        continue;
      }
      out.records[p.index] = std::move(rec);
      out.source[p.index] = i;
    }
  }
  return out;
}

// A traced sweep's points come with their trace files, complete: each opens with HDF5 and holds
// the group of every run of its point file. A point whose traces are missing or broken counts as
// missing (dropped here with --allow-incomplete, refused without).
void DropPointsWithBrokenTraces(const std::vector<fs::path>& inputs,
                                const std::vector<PlannedPoint>& planned, bool allow_incomplete,
                                GatheredPoints& points) {
  for (const PlannedPoint& p : planned) {
    if (!points.records[p.index]) continue;
    const fs::path file = inputs[points.source[p.index]] / "traces" / p.name / "traces.h5";
    std::vector<std::string> groups;
    for (const RunSummary& run : points.records[p.index]->runs) {
      groups.push_back("/runs/" + run.scenario + "/" + run.controller);
    }
    const std::string problem = CheckTraceFile(file, groups);
    if (problem.empty()) continue;
    if (!allow_incomplete) {
      throw InputError(file.string(), "",
                       problem + ": point " + p.name +
                           " is not complete (run its shard again, or merge with "
                           "--allow-incomplete to leave it out)");
    }
    points.records[p.index].reset();
  }
}

void RefuseMissingPoints(const std::vector<fs::path>& inputs,
                         const std::vector<PlannedPoint>& planned, const GatheredPoints& points) {
  std::vector<std::string> missing;
  for (const PlannedPoint& p : planned) {
    if (!points.records[p.index]) missing.push_back(p.name);
  }
  if (missing.empty()) return;
  std::string list;
  for (std::size_t k = 0; k < std::min<std::size_t>(missing.size(), 10); ++k) {
    list += (k ? ", " : "") + missing[k];
  }
  if (missing.size() > 10) list += ", ...";
  throw InputError(inputs[0].string(), "",
                   std::to_string(missing.size()) + " of " + std::to_string(planned.size()) +
                       " points are missing from the inputs (" + list +
                       "): run their shards, or merge with --allow-incomplete");
}

}  // namespace

SweepOutputs MergeSweeps(const std::vector<fs::path>& inputs, const fs::path& out_dir,
                         bool allow_incomplete) {
  const MergePlan merge = ReadMergePlan(inputs);
  const std::vector<PlannedPoint>& planned = merge.planned;
  GatheredPoints points = GatherPoints(inputs, planned);
  const bool traced = merge.plan.value("trace_every", 0) > 0;
  if (traced) DropPointsWithBrokenTraces(inputs, planned, allow_incomplete, points);
  if (!allow_incomplete) RefuseMissingPoints(inputs, planned, points);

  // One merge into a folder at a time, and only into a sweep's folder (folder_lock.hpp); an input
  // folder may be the output. Everything the merge writes is staged beside its final name and
  // committed at once with the metrics files (output_commit.hpp): points/ and traces/ as whole
  // folders, so the output holds exactly the merged points, and a failure anywhere (disk full, a
  // folder in the way, a signal) leaves the earlier output as it was. The staged files are the
  // inputs' content, links followed (StagingFolder::AddFile): the output is self-contained.
  const FolderLock lock(out_dir, OutputKind::kMerge, FolderLock::Mode::kFailIfHeld);
  for (const PlannedPoint& p : planned) {
    if (PointLock::IsHeld(PointFile(out_dir, p.name))) {
      throw OutputError("output folder '" + out_dir.string() + "' is in use by a sweep (point " +
                        p.name + " is running): merge when it has finished");
    }
  }
  RemoveStaleTemporaries(out_dir);
  OutputCommit commit;
  std::optional<TemporaryOutputFile> plan_file;
  if (PlanNeedsWriting(out_dir, merge.text, "'" + inputs[0].string() + "'")) {
    plan_file.emplace(out_dir / "sweep.json");
    plan_file->Write(merge.text);
    plan_file->Finish();
    commit.Replace(*plan_file);
  }
  StagingFolder staged_points(out_dir / "points");
  std::optional<StagingFolder> staged_traces;
  if (traced) {
    staged_traces.emplace(out_dir / "traces");
    commit.Replace(*staged_traces);
  } else {
    commit.Remove(out_dir / "traces");
  }
  commit.Replace(staged_points);
  std::vector<const PointRecord*> present;
  for (const PlannedPoint& p : planned) {
    if (!points.records[p.index]) continue;
    present.push_back(&*points.records[p.index]);
    const fs::path& in = inputs[points.source[p.index]];
    staged_points.AddFile(PointFile(in, p.name), p.name + ".json");
    if (staged_traces) staged_traces->AddTree(in / "traces" / p.name, p.name);
  }
  return WriteOutputs(out_dir, merge.plan, Shard{}, planned.size(), present, commit);
}

}  // namespace cranebench
