// Tune files: what `cranebench tune` optimises (harness/tune/tune.hpp runs it). A law, the
// training scenarios, the gain-set keys to search with their bounds, the objective, the search
// (a global NLopt stage, then a local one, with a fixed seed) and the budget. Read strictly like
// every input: unknown keys, wrong types and bad values are InputErrors naming the file, the JSON
// pointer and the reason; `extends` works as for scenarios. scenarios/tune.schema.json is the
// JSON Schema, scenarios/README.md "Tune files" the key table.
//
//   { "description": "...",
//     "law": "ngo-hong-smc",                       // required; not "passive"
//     "training": ["c1-waves", "my.json"]           // required: shipped names or files, or
//               | {"sweep": "sweeps/x.json"},       //   every point of a sweep file
//     "gains": "retuned",                           // the starting gain set (default
//                                                   //   paper-saturated): every key not tuned, and
//                                                   //   the start of the search
//     "set": ["/simulation/duration_s=20"],         // --set overrides of every training run
//     "integrator": {..} | "scenario",              // as a sweep's: default the fast path (erk)
//     "keys": { "k_smc_N": {"min": 1, "max": 400, "scale": "log", "axes": "both",
//                           "start": [80, 150]}, .. },    // required, at least one key
//     "objective": { "threshold": "0.02rad", "chattering_limit_N_per_s": 500, .. },
//     "search": { "seed": 1, "global": {"algorithm": "GN_CRS2_LM", "evaluations": 180,
//                                       "population": 0},
//                 "local": {"algorithm": "LN_BOBYQA", "xtol": 1e-4, "initial_step": 0.1} },
//     "budget": { "evaluations": 300, "wall_time_s": 3600 } }
//
// Parameters. Each key gives one parameter, or two for a per-axis pair (x, y) with "axes":
// "both" (the default); "tied" searches one value used on both axes, "x" / "y" one axis (the
// other keeps the starting gain set's value). The parameters are ordered by key name, x before
// y. The search runs on the unit cube: parameter j at u_j ∈ [0, 1] is
//   linear: min + u (max − min),   log: exp(ln min + u (ln max − ln min)),
// clamped to [min, max] (so rounding never leaves the bounds the loader checked); the start point
// u = UnitOf(start) is the start value exactly, u = 0 and 1 the bounds.
//
// Checked here, before any run: every bound is a value the gain set accepts (the gain-set loader
// decides, with its own reason: "must be > 0, got 0"), max > min, log bounds > 0, the start
// within the bounds, the gain set valid at every corner of every pair of parameters (the
// gain set's cross-field rules, condition (14) and K*(0) >= the K* floor, each involve two keys and
// are linear, so that covers the whole box), the key used by the law, and no training scenario's
// gain_overrides setting a tuned key (the tuned value would not reach that run).
#pragma once

#include <concepts>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include <nlohmann/json.hpp>

#include "controllers/controller.hpp"
#include "core/fields.hpp"
#include "scenarios/reader/scenario.hpp"

namespace cranebench {

enum class TuneScale { kLinear, kLog };

// One dimension of the search.
struct TuneParameter {
  std::string key;      // gain-set key, "k_smc_N"
  std::string section;  // a loaded law's gain: the law's gain-set section ("pd-swing"); else ""
  int axis = -1;        // the element of a pair (0 x, 1 y); -1 a scalar key or a tied pair
  bool tied = false;    // a pair searched as one value on both axes
  std::string name;     // "k_smc_N/0", "k_smc_N" (scalar or tied)
  std::string pointer;  // where its bounds are written, "/keys/k_smc_N"
  double min = 0.0, max = 0.0;
  TuneScale scale = TuneScale::kLinear;
  double start = 0.0;       // in [min, max]
  double other_axis = 0.0;  // one axis of a pair searched: the other's value (starting gain set)

  // u ∈ [0, 1] → the gain value (see the top of this file), and back (for the start point).
  double ValueAt(double u) const;
  double UnitOf(double value) const;
};

// What a training evaluation scores (docs/tuning.md, "The objective"): t_red at `threshold` over
// every window of every run, `never` (or a failed run) counted as the window's length, plus
// penalties in seconds for chattering and tracking error above their limits and for failed runs.
struct TuneObjective {
  enum class Threshold { k002Rad, k005Rad, k10Pct };
  Threshold threshold = Threshold::k002Rad;
  std::string threshold_name = "0.02rad";
  double chattering_limit_N_per_s = 500.0;  // on chattering_ux + chattering_uy
  double chattering_weight_s = 100.0;
  double tracking_limit_m = 0.02;  // on rms_tracking_error_after_5s_m
  double tracking_weight_s = 100.0;
  double failure_weight_s = 100.0;
};

inline constexpr FieldChoice kTuneThresholdNames[] = {
    {"0.02rad", static_cast<int>(TuneObjective::Threshold::k002Rad)},
    {"0.05rad", static_cast<int>(TuneObjective::Threshold::k005Rad)},
    {"10pct", static_cast<int>(TuneObjective::Threshold::k10Pct)}};

// A penalty is weight × metric / limit: with limits >= kMinObjectiveLimit and weights <=
// kMaxObjectiveWeight_s it is at most 1e12 × the metric, finite for any metric a run has (a limit
// of 1e-308 made every chattering an infinite objective).
inline constexpr double kMinObjectiveLimit = 1e-6;
inline constexpr double kMaxObjectiveWeight_s = 1e6;

// The keys of "objective" (core/fields.hpp); threshold_name follows threshold.
template <class Self, class Visitor>
requires std::same_as<std::remove_const_t<Self>, TuneObjective>
void VisitFields(Self& o, Visitor&& visit) {
  constexpr FieldRule kLimit =
      AtLeast(kMinObjectiveLimit, "(a smaller limit makes the penalty overflow)");
  constexpr FieldRule kWeight = InRange(0.0, kMaxObjectiveWeight_s);
  visit(Field("threshold",
              "the t_red threshold A: 0.02 rad, 0.05 rad or 10 % of the window's peak swing")
            .Names(kTuneThresholdNames),
        o.threshold);
  visit(Field("chattering_limit_N_per_s", "C_lim: chattering (x+y) above it is penalised")
            .Unit("N/s")
            .Range(kLimit),
        o.chattering_limit_N_per_s);
  visit(Field("chattering_weight_s", "w_C: per 100 % excess over C_lim, averaged over the runs")
            .Unit("s")
            .Range(kWeight),
        o.chattering_weight_s);
  visit(Field("tracking_limit_m", "E_lim: RMS tracking error after 5 s above it is penalised")
            .Unit("m")
            .Range(kLimit),
        o.tracking_limit_m);
  visit(Field("tracking_weight_s", "w_E: per 100 % excess over E_lim, averaged over the runs")
            .Unit("s")
            .Range(kWeight),
        o.tracking_weight_s);
  visit(
      Field("failure_weight_s", "w_F: times the fraction of failed runs").Unit("s").Range(kWeight),
      o.failure_weight_s);
}

// One stage of the search: an NLopt algorithm by its NLopt name ("GN_CRS2_LM", "LN_BOBYQA").
struct TuneStage {
  std::string algorithm;
  std::size_t evaluations = 0;  // global: its budget; local: what the budget leaves
  std::size_t population = 0;   // global: 0 = NLopt's default
  double xtol = 1e-4;           // local: stop when a step moves every u by less [unit cube]
  double initial_step = 0.1;    // local: first step on the unit cube
};

// The NLopt algorithms a stage may name, by their NLopt names.
enum class GlobalTuneAlgorithm { kCrs2Lm, kEsch, kDirectL, kDirectLRand, kIsres };
enum class LocalTuneAlgorithm { kBobyqa, kSbplx, kNelderMead, kCobyla };
inline constexpr FieldChoice kGlobalTuneAlgorithmNames[] = {
    {"GN_CRS2_LM", static_cast<int>(GlobalTuneAlgorithm::kCrs2Lm)},
    {"GN_ESCH", static_cast<int>(GlobalTuneAlgorithm::kEsch)},
    {"GN_DIRECT_L", static_cast<int>(GlobalTuneAlgorithm::kDirectL)},
    {"GN_DIRECT_L_RAND", static_cast<int>(GlobalTuneAlgorithm::kDirectLRand)},
    {"GN_ISRES", static_cast<int>(GlobalTuneAlgorithm::kIsres)}};
inline constexpr FieldChoice kLocalTuneAlgorithmNames[] = {
    {"LN_BOBYQA", static_cast<int>(LocalTuneAlgorithm::kBobyqa)},
    {"LN_SBPLX", static_cast<int>(LocalTuneAlgorithm::kSbplx)},
    {"LN_NELDERMEAD", static_cast<int>(LocalTuneAlgorithm::kNelderMead)},
    {"LN_COBYLA", static_cast<int>(LocalTuneAlgorithm::kCobyla)}};
const std::vector<std::string>& GlobalTuneAlgorithms();  // GN_CRS2_LM first (the default)
const std::vector<std::string>& LocalTuneAlgorithms();   // LN_BOBYQA first (the default)

// The "search" and "budget" sections of a tune file as written (LoadTune turns them into
// TuneDefinition's seed, global, local, evaluations and wall_time_s): their field tables are the
// reader's, the schema's and the key tables'. The rules that involve the budget or the number of
// parameters are Validate's; the ranges they bound are documented as validated ranges.
struct TuneGlobalSection {
  GlobalTuneAlgorithm algorithm = GlobalTuneAlgorithm::kCrs2Lm;
  std::int64_t evaluations = 0;  // absent: 60 % of the budget less 1 (the caller's)
  std::int64_t population = 0;   // 0 = NLopt's default
};
struct TuneLocalSection {
  LocalTuneAlgorithm algorithm = LocalTuneAlgorithm::kBobyqa;
  double xtol = 1e-4;
  double initial_step = 0.1;
};
struct TuneSearchSection {
  std::int64_t seed = 1;
  TuneGlobalSection global;
  TuneLocalSection local;

  // ParameterError "global/evaluations", "global/population", "local/initial_step", ...: the
  // table's ranges, then the rules of the stages (`population_given`: the file names one).
  void Validate(std::int64_t budget, std::size_t parameters, bool population_given) const;
};
inline constexpr std::int64_t kMaxTuneEvaluations = 1000000;
struct TuneBudgetSection {
  std::int64_t evaluations = 300;  // the start point's evaluation included
  double wall_time_s = std::numeric_limits<double>::quiet_NaN();  // NaN: none
};

template <class Self, class Visitor>
requires std::same_as<std::remove_const_t<Self>, TuneGlobalSection>
void VisitFields(Self& g, Visitor&& visit) {
  visit(Field("algorithm", "NLopt global algorithm").Names(kGlobalTuneAlgorithmNames), g.algorithm);
  visit(Field("evaluations", "its evaluations, at most the budget less 1 (0: no global stage)")
            .Unit("-")
            .ValidatedRange(NonNegative())
            .WhenAbsent("60 % of the budget less 1"),
        g.evaluations);
  visit(Field("population",
              "0 = NLopt's default, else at least parameters + 1; not for the DIRECT algorithms")
            .Unit("-")
            .ValidatedRange(InRange(0, 100000)),
        g.population);
}

template <class Self, class Visitor>
requires std::same_as<std::remove_const_t<Self>, TuneLocalSection>
void VisitFields(Self& l, Visitor&& visit) {
  visit(Field("algorithm", "NLopt local algorithm").Names(kLocalTuneAlgorithmNames), l.algorithm);
  visit(Field("xtol", "stop when a step moves every u by less (unit cube)")
            .Unit("-")
            .Range(Positive()),
        l.xtol);
  visit(Field("initial_step",
              "its first step on the unit cube; at most 0.5 for LN_BOBYQA (NLopt's rule)")
            .Unit("-")
            .Range(InRange(1e-9, 1.0)),
        l.initial_step);
}

template <class Self, class Visitor>
requires std::same_as<std::remove_const_t<Self>, TuneSearchSection>
void VisitFields(Self& s, Visitor&& visit) {
  visit(Field("seed", "nlopt::srand seed").Unit("-").Range(NonNegative()), s.seed);
  visit(Field("global", "the global stage"), s.global);
  visit(Field("local", "the local stage, from the best point, with the rest of the budget"),
        s.local);
}

template <class Self, class Visitor>
requires std::same_as<std::remove_const_t<Self>, TuneBudgetSection>
void VisitFields(Self& b, Visitor&& visit) {
  visit(Field("evaluations", "evaluations in all, the start point's included")
            .Unit("-")
            .Range(InRange(1, kMaxTuneEvaluations)),
        b.evaluations);
  visit(Field("wall_time_s", "wall time of one invocation; the log resumes a tune it ended")
            .Unit("s")
            .Range(NanAllowed(Positive()))
            .WhenAbsent("no limit"),
        b.wall_time_s);
}

struct TuneDefinition {
  std::string file;  // as given
  std::string description;
  ControlLaw law = ControlLaw::kNgoHongSmc;
  std::string gains_ref;       // as written (default "paper-saturated")
  std::string gains;           // what LoadGainSet gets: shipped name or resolved path
  nlohmann::json start_gains;  // the starting gain set, resolved (no extends)
  // The training scenarios, loaded with the integrator and `set` overrides (and, from a sweep,
  // each point's), named as a sweep names them ("c1-waves", "payload-rope.p0003").
  std::vector<Scenario> training;
  std::string training_sweep;  // the sweep file, when the training set is one
  std::vector<std::string> set;
  nlohmann::json integrator;  // null: each scenario's own
  std::string integrator_note;
  std::vector<TuneParameter> parameters;
  TuneObjective objective;
  std::uint64_t seed = 1;
  TuneStage global, local;
  std::size_t evaluations = 300;      // the whole budget, the start point's evaluation included
  std::optional<double> wall_time_s;  // per invocation; not part of the hash
  // The definition as resolved (training scenarios and gain set included, wall_time_s left out),
  // and its FNV-1a 64: a tune log belongs to the definition with the same hash.
  nlohmann::ordered_json resolved;
  std::string hash;
};

// Reads and validates a tune file (see the top of this file). Throws InputError.
// `integrator_preset`: `--integrator NAME`, which overrides the file's integrator (and so is part
// of the tune's hash: a log written with another integrator is refused).
TuneDefinition LoadTune(const std::filesystem::path& path, std::string_view integrator_preset = {});

// The gain-set patch of a point of the search (one value per parameter): {"alpha": 3.2,
// "k_smc_N": [80, 151.5]}, pair elements not searched taken from the starting gain set.
nlohmann::json TuneGainPatch(const TuneDefinition& tune, const std::vector<double>& values);

// The gain sets of `scenario` at a point of the search: its gains (the tune's starting gain set)
// patched with `patch`, then with the scenario's own gain_overrides, as `cranebench run --gains
// <the written best gain set>` loads it.
GainSet LoadTuneGainSet(const TuneDefinition& tune, const Scenario& scenario,
                        const nlohmann::json& patch);

}  // namespace cranebench
