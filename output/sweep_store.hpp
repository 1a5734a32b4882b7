// What a sweep keeps on disk, and everything derived from it (the runner is
// harness/batch/sweep.hpp, the sweep file scenarios/reader/sweep_file.hpp).
//
// Output directory:
//   sweep.json         the plan: version, definition, hashes of the bases and gain sets, every
//                      point (index, name, base, axis values). A resumed sweep must match it.
//   points/pNNNN.json  one finished point (its overrides and the `run` metrics of each controller),
//                      written atomically when the point's last run ends. Present = finished.
//   metrics.json/.csv  every run of the finished points in point order, schema of `cranebench run`
//                      plus the fields point, point_name, base, axis_values (CSV: trailing
//                      columns).
//   aggregate.json     statistics per controller: over all points, per base, per grid-axis value.
//   traces/pNNNN/      with --trace-every N > 0: the `run` outputs of the point (traces.h5, ...).
// Every output is derived from the point files alone, so a sweep, a resumed sweep and a merge of
// shards write the same bytes (the per-run "timing" members hold wall times and differ).
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "output/output_commit.hpp"
#include "output/run_outputs.hpp"
#include "scenarios/reader/sweep_file.hpp"

namespace cranebench {

// A finished point, as read back from its file (fresh points too: every output is derived from
// the files' content).
struct PointRecord {
  std::size_t index = 0;
  std::string name, base;
  nlohmann::json values;  // array, one per axis
  std::vector<RunSummary> runs;
};

// The plan's view of one point: what its file must say.
struct PlannedPoint {
  std::size_t index = 0;
  std::string name, base;
  nlohmann::json values;
  std::vector<std::string> controllers;
};

// A plan read back from disk (merge) is checked before any of it is used as an index or a file
// name: point i must be number i, its name "p" and at least four digits of i (so it names a file
// inside the output directory), and its base one of the plan's bases.
struct PlanError {
  std::string pointer;
  std::string reason;
};

// What the output files hold (the sweep's or the merge's).
struct SweepOutputs {
  std::filesystem::path metrics_json, metrics_csv, aggregate_json;
  std::size_t points_expected = 0;  // points of the shard (or of the sweep, for merge)
  std::size_t points_finished = 0;
  std::size_t runs = 0, failed_runs = 0;
  bool complete() const { return points_finished == points_expected; }
  std::string table;  // the aggregate table (AggregateTable)
};

// The plan (sweep.json) of a sweep, its points and its --trace-every (a resumed sweep or a shard
// must trace as the others did).
nlohmann::ordered_json MakePlan(const SweepDefinition& sweep, const std::vector<SweepPoint>& points,
                                int trace_every);
// The plan's points, checked (throws PlanError).
std::vector<PlannedPoint> PlannedPoints(const nlohmann::json& plan);
// Whether out/sweep.json must be written: it is missing, or it is the same sweep written
// differently. InputError naming the first difference when it is another sweep (`what` names the
// sweep in the message).
bool PlanNeedsWriting(const std::filesystem::path& out, const std::string& plan_text,
                      const std::string& what);
// Writes out/sweep.json when PlanNeedsWriting says so.
void WriteOrCheckPlan(const std::filesystem::path& out, const std::string& plan_text,
                      const std::string& what);
// Where two documents first differ, as a pointer ("/points/3").
std::string FirstDifference(const nlohmann::json& a, const nlohmann::json& b,
                            const std::string& pointer = "");

// out/points/<name>.json
std::filesystem::path PointFile(const std::filesystem::path& out, const std::string& name);
// The text of a point file for a point and its runs (as MetricsJson writes them).
std::string PointFileText(const SweepPoint& point, const std::string& base,
                          const std::vector<RunSummary>& runs);
// Reads a point file strictly and checks it against the plan (InputError naming `file`).
PointRecord ParsePointRecord(const std::string& text, const std::string& file,
                             const PlannedPoint& expected);
// The runs of a record as MetricsJson writes them, without the wall times.
nlohmann::json RunsWithoutTiming(const PointRecord& record);

// metrics.json, metrics.csv and aggregate.json of the present points (in point order), committed
// together with whatever `commit` already holds (a merge's points, traces and plan).
SweepOutputs WriteOutputs(const std::filesystem::path& out, const nlohmann::json& plan,
                          const Shard& shard, std::size_t expected,
                          const std::vector<const PointRecord*>& records,
                          OutputCommit commit = OutputCommit());

// Linear interpolation between order statistics (NumPy's default, Hyndman–Fan type 7) of sorted,
// non-empty values; q in [0, 1].
double Percentile(const std::vector<double>& sorted, double q);
// The printed summary of an aggregate.json document.
std::string AggregateTable(const nlohmann::json& aggregate);

}  // namespace cranebench
