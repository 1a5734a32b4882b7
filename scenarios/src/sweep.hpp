// `cranebench sweep` and `cranebench merge` (issue 6): a base scenario (or several), a controller
// list and axes that vary any scenario value by JSON pointer, run as independent points on the
// worker pool of RunBatch, stored point by point so that an interrupted sweep resumes, sharded
// deterministically across processes or machines and merged back bit for bit.
//
// Sweep file (strict: unknown keys, wrong types and bad values are InputErrors naming the file,
// the JSON pointer and the reason; `extends` works as for scenarios):
//   { "description": "...",
//     "base": "c1-waves" | "my.json" | [..],  // shipped name, or path relative to the sweep file
//     "set": ["/simulation/duration_s=20"],   // fixed --set overrides of every point (optional)
//     "integrator": {..} | "scenario",        // optional: default the fast path (erk, see
//                                             // SweepDefaultIntegrator); "scenario": each base's
//     "controllers": ["proposed-asmc", ..],   // optional: default each base's own list
//     "gains": "retuned",                     // optional: default each base's own gain set
//     "seed": 1, "mode": "grid" | "zip",      // optional: 1, "grid"
//     "axes": [ { "name": "mass",             // optional label (default: the first pointer)
//                 "pointer": "/plant/payload_mass_kg"  |  "pointers": [..],
//                 "operation": "set" | "scale",  // optional: "scale" multiplies the base value
//                 "values": [..] | "linspace": [start, stop, n] |
//                 "random": { "distribution": "uniform" | "log-uniform", "low", "high",
//                             | "normal", "mean", "std",   "samples": n } } ] }
//
// Points. Grid and linspace axes are grid axes; random axes draw one value per point.
//   grid: point = (base b, grid combination g, replicate r), index p = (b·G + g)·S + r, where G is
//         the product of the grid axis sizes (first axis slowest) and S the `samples` of the
//         random axes (all random axes must agree; 1 without random axes).
//   zip:  every axis has the same length n (random: samples); point (b, i) takes the i-th value
//         of each axis, p = b·n + i.
// A point's overrides are "/simulation/integrator=<the sweep's integrator>" (unless "scenario"),
// the sweep's `set`, then "<pointer>=<value>" for each pointer of each
// axis (for "scale": the base's value times the axis value). Its name is "p" + index, zero-padded
// to at least 4 digits ("p0007"); its runs are named "<base>.<point name>".
//
// Random draws are platform independent: the generator of point p, axis a is std::mt19937_64
// seeded with std::seed_seq{seed (low, high 32 bits), p (low, high), a} (both fully specified by
// the standard); distributions are computed here from its raw 64-bit output, never with
// std::*_distribution (whose algorithms differ between standard libraries):
//   uniform      u = (x >> 11) · 2⁻⁵³ ∈ [0, 1)  →  low + (high − low)·u
//   log-uniform  exp(ln low + (ln high − ln low)·u)
//   normal       Box–Muller: mean + std · √(−2 ln(1 − u₁)) · cos(2π u₂)
// (log, exp and cos come from the C library: identical on one platform, last-bit differences
// are possible between libms.)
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

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "controllers/controller.hpp"

namespace cranebench {

// Raw-output distributions (see above).
double UniformUnit(std::mt19937_64& rng);  // [0, 1), 53 random bits
double DrawUniform(std::mt19937_64& rng, double low, double high);
double DrawLogUniform(std::mt19937_64& rng, double low, double high);
double DrawNormal(std::mt19937_64& rng, double mean, double std_dev);
// The generator of (seed, point, axis).
std::mt19937_64 PointAxisGenerator(std::uint64_t seed, std::size_t point, std::size_t axis);

enum class AxisOperation { kSet, kScale };
enum class Distribution { kUniform, kLogUniform, kNormal };

struct RandomAxis {
  Distribution distribution = Distribution::kUniform;
  double low = 0.0, high = 0.0;      // uniform, log-uniform (0 < low for log-uniform)
  double mean = 0.0, std_dev = 0.0;  // normal
  std::size_t samples = 0;
};

struct SweepAxis {
  std::string name;                   // label in outputs; unique within the sweep
  std::vector<std::string> pointers;  // RFC 6901 pointers into the scenario document
  AxisOperation operation = AxisOperation::kSet;
  std::vector<nlohmann::json> values;  // grid axis: the values, in order
  std::optional<RandomAxis> random;    // random axis: drawn per point
  bool is_random() const { return random.has_value(); }
};

struct SweepBase {
  std::string ref;  // as written in the sweep file
  std::filesystem::path path;
  std::string name;                     // file stem; unique within the sweep
  nlohmann::json resolved;              // the scenario document after extends and the sweep's `set`
  std::vector<ControlLaw> controllers;  // the sweep's list, else the scenario's own
  std::string scenario_hash;            // FNV-1a 64 of the resolved document
  std::string gains_hash;               // FNV-1a 64 of the resolved gain set
};

enum class SweepMode { kGrid, kZip };

struct SweepDefinition {
  std::string file;  // the sweep file as given
  std::string description;
  std::vector<SweepBase> bases;
  std::vector<std::string> set;  // fixed overrides
  std::string gains_ref;         // as written (empty: each base's own gain set)
  std::string gains;             // what RunBatch gets: shipped name or resolved path
  std::vector<SweepAxis> axes;
  std::uint64_t seed = 1;
  SweepMode mode = SweepMode::kGrid;
  // The integrator section every point runs on (null: each base's own), also the first of `set`,
  // and where it came from, in words for the command's output ("the sweep default (...)", "the
  // sweep file's", "each base's own").
  nlohmann::json integrator;
  std::string integrator_note;
};

// Where a sweep's integrator goes in every point's scenario.
inline constexpr const char* kIntegratorPointer = "/simulation/integrator";

// The integrator a sweep runs on unless its file says "integrator": "scenario" or gives one: the
// fast path (README "Integrator study").
nlohmann::json SweepDefaultIntegrator();

// Reads and validates a sweep file (every base loads with the `set` overrides, every axis pointer
// resolves in every base, values of "scale" axes are numbers). Throws InputError.
SweepDefinition LoadSweep(const std::filesystem::path& path);

struct SweepPoint {
  std::size_t index = 0;
  std::string name;                    // "p0007"
  std::size_t base = 0;                // into SweepDefinition::bases
  std::vector<nlohmann::json> values;  // one per axis (for "scale": the factor)
  std::vector<std::string> overrides;  // the --set strings of this point
};

// Every point of the sweep, in index order (see the top of this file).
std::vector<SweepPoint> ExpandSweep(const SweepDefinition& sweep);

// --shard K/N: the points with index mod N == K.
struct Shard {
  std::size_t index = 0, count = 1;
  bool Contains(std::size_t point) const { return point % count == index; }
  std::string ToString() const;
};
// "K/N" with 0 <= K < N; throws InputError("--shard", "", reason).
Shard ParseShard(std::string_view text);

struct SweepSettings {
  unsigned jobs = 0;    // 0: hardware threads
  int trace_every = 0;  // 0: no traces
  std::filesystem::path out_dir = "sweep-out";
  Shard shard;
  // Set from a signal handler: no new point starts, running ones stop and are discarded.
  const std::atomic<bool>* cancel = nullptr;
};

struct SweepProgress {
  std::size_t done = 0, total = 0;  // points of this invocation
  double elapsed_s = 0.0;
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

struct SweepResult {
  SweepOutputs outputs;
  std::size_t points_resumed = 0;  // finished by an earlier invocation
  std::size_t points_run = 0;      // finished by this one
  std::size_t runs_run = 0;
  double run_wall_s = 0.0;  // wall time of this invocation's runs
  unsigned jobs = 1;
  bool interrupted = false;
  double runs_per_second() const {
    return run_wall_s > 0.0 ? static_cast<double>(runs_run) / run_wall_s : 0.0;
  }
};

// Runs the points of the shard that have no point file yet and writes the outputs. Throws
// InputError (bad sweep, output directory of another sweep, corrupt point file) and OutputError.
SweepResult RunSweep(const SweepDefinition& sweep, const SweepSettings& settings,
                     const std::function<void(const SweepProgress&)>& progress = nullptr);

// Combines the output directories of shards (or partial runs) of ONE sweep into `out_dir`, which
// then holds what the unsharded sweep writes. Every point must be present unless
// allow_incomplete; a point present twice must agree (timing aside). `out_dir` may be one of the
// inputs. Throws InputError naming the directory and file at fault, OutputError.
SweepOutputs MergeSweeps(const std::vector<std::filesystem::path>& inputs,
                         const std::filesystem::path& out_dir, bool allow_incomplete = false);

// Linear interpolation between order statistics (NumPy's default, Hyndman–Fan type 7) of sorted,
// non-empty values; q in [0, 1].
double Percentile(const std::vector<double>& sorted, double q);

// The printed summary of an aggregate.json document.
std::string AggregateTable(const nlohmann::json& aggregate);

}  // namespace cranebench
