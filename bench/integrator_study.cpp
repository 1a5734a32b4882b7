// Integrator study: cost and accuracy of every integrator candidate on the closed loop, the data
// that decides the default integrators (bench/README.md, "Integrator study"; README.md, "Accuracy
// bar"; results/INTEGRATOR_STUDY.md).
//
//   cranebench_integrator_study [--scenario NAME] [--duration S] [--reference erk-dp54|adams]
//                               [--out results/integrator_study/harsh-<gains>.csv] [--repeat N]
//                               [--gains NAME]... [--filter TEXT]
//
// For each gain set (paper-saturated, retuned) and each law (the three sliding-mode laws, and
// passive as a control), on a shipped scenario (--scenario, default harsh) loaded through the
// project's loader:
//   - a reference run: the project's Dormand–Prince 5(4) pair at rtol 1e-12, atol 1e-14 (one-step:
//     it restarts at every input jump of the zero-order hold with nothing to lose, and its
//     trajectory agrees with CVODE Adams at rtol 1e-12 to the figures of the candidate
//     "adams rtol=1e-12"), or CVODE Adams at rtol 1e-12 (--reference adams);
//   - per candidate (a JSON object for /simulation/integrator, bench/harsh_setup.hpp), one recorded
//     run for accuracy and --repeat unrecorded runs for cost;
//   - cost: CPU seconds per 100 s run (median of the --repeat runs, CPU time of this thread, so
//     other processes on the machine only disturb it through shared caches and frequency), steps
//     and RHS evaluations per sample period;
//   - accuracy against the reference (sim/run_comparison.hpp): max |Δx|, |Δy|, |Δδ|, |Δθ| over
//     every 1 kHz sample, and the relative change of every swing metric of ListMetrics (the
//     w<i>.* window metrics: peak and RMS swing, decay τ, every t_red); a metric that is null
//     ("never") in one run and finite in the other is a mismatch, reported by name, and makes the
//     maximum relative change infinite.
// tools/integrator_study_table.py applies the accuracy bar (README "Accuracy bar") to the CSV.
// A candidate that today's loader refuses (a method or key of a branch not merged yet) is reported
// as "unavailable (reason)" and skipped.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <exception>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <sys/utsname.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "bench/harsh_setup.hpp"
#include "controllers/law_table.hpp"
#include "core/format.hpp"
#include "core/metrics.hpp"
#include "output/atomic_file.hpp"
#include "scenarios/reader/integrator_presets.hpp"
#include "sim/run_comparison.hpp"

namespace cranebench::bench {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Candidate {
  std::string name;
  std::string family;  // the plot's marker group
  nlohmann::json integrator;
};

// The candidates, in the order of the table. max_order 0 is CVODE's own order selection (up to
// 12); initial_step_s = 0 leaves the key out (CVODE's own estimate). "adams rtol=1e-6 maxord=2" is
// the CVODE default before the accuracy bar, kept for the record; "adams rtol=1e-12" and "erk dp54
// rtol=1e-11" measure the reference against an independent method and against itself.
std::vector<Candidate> Candidates() {
  std::vector<Candidate> c;
  c.push_back({"adams rtol=1e-6 maxord=2", "adams", AdamsIntegrator(1e-6, 2)});
  const std::vector<std::tuple<const char*, double, std::vector<int>>> adams = {
      {"1e-7", 1e-7, {0}},
      {"1e-8", 1e-8, {0, 2, 5}},
      {"1e-9", 1e-9, {0, 5}},
      {"1e-10", 1e-10, {0}},
      {"1e-12", 1e-12, {0}}};
  for (const auto& [label, rtol, orders] : adams) {
    for (int max_order : orders) {
      const std::string order_label =
          max_order > 0 ? " maxord=" + std::to_string(max_order) : std::string();
      c.push_back({std::string("adams rtol=") + label + order_label, "adams",
                   AdamsIntegrator(rtol, max_order)});
    }
  }
  for (const auto& [h0_label, h0] : {std::pair{"", 0.0}, std::pair{" h0=1e-4", 1e-4}}) {
    c.push_back({std::string("adams-reinit rtol=1e-8") + h0_label, "adams-reinit",
                 AdamsReinitIntegrator(1e-8, h0, 0)});
  }
  c.push_back({"bdf rtol=1e-8", "bdf", BdfIntegrator(1e-8)});
  c.push_back({"arkode-erk bs32 rtol=1e-6", "arkode-erk",
               ExplicitRkIntegrator("arkode-erk", kBogackiShampine32, 1e-6)});
  const std::vector<std::pair<const char*, const char*>> tableaus = {{"bs32", kBogackiShampine32},
                                                                     {"dp54", kDormandPrince54}};
  for (const auto& [short_name, tableau] : tableaus) {
    for (const auto& [label, rtol] :
         {std::pair{"1e-6", 1e-6}, std::pair{"1e-7", 1e-7}, std::pair{"1e-8", 1e-8}}) {
      c.push_back({std::string("erk ") + short_name + " rtol=" + label, "erk",
                   ExplicitRkIntegrator("erk", tableau, rtol)});
    }
  }
  c.push_back({"erk dp54 rtol=1e-11", "erk", ExplicitRkIntegrator("erk", kDormandPrince54, 1e-11)});
  for (int substeps : {1, 2}) {
    c.push_back({"rk4 x" + std::to_string(substeps), "rk4", Rk4Integrator(substeps)});
  }
  return c;
}

using RecordedRun = ComparedRun;

RecordedRun RecordRun(const HarshSetup& setup, ControlLaw law) {
  return RecordComparedRun(setup.Problem(law), setup.scenario.window_starts_s);
}

struct Row {
  std::string law, gains, candidate, family, integrator_json;
  std::string status;  // ok, failed, unavailable, reference-failed, nondeterministic
  std::string reason;
  double load_1min = 0.0;
  int repeats = 0;
  std::vector<double> cpu_s;  // per unrecorded run
  std::vector<double> wall_s;
  long samples = 0;
  SolverStats solver;
  std::optional<long> rejected_steps;  // when SolverStats has the field (a later branch)
  TrajectoryDifference trajectory;
  MetricComparison metrics;
  std::string identical_to;
  double duration_s = 0.0;
};

// SolverStats::rejected_steps exists only once the explicit-RK branch is merged.
template <typename Stats>
std::optional<long> RejectedSteps(const Stats& s) {
  if constexpr (requires { s.rejected_steps; }) {
    return static_cast<long>(s.rejected_steps);
  } else {
    return std::nullopt;
  }
}

double Median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double Max(const std::vector<double>& v) {
  return v.empty() ? std::nan("") : *std::max_element(v.begin(), v.end());
}
double Min(const std::vector<double>& v) {
  return v.empty() ? std::nan("") : *std::min_element(v.begin(), v.end());
}

double MaxRelSwing(const Row& r) {
  return r.metrics.max_swing();
}

double CpuPer100s(const Row& r) {
  return Median(r.cpu_s) * 100.0 / r.duration_s;
}

// /proc/loadavg's 1-minute figure; NaN (and a note on stderr once) if it cannot be read.
double LoadAverage1() {
  std::ifstream f("/proc/loadavg");
  double load = std::nan("");
  if (!(f >> load)) {
    static bool warned = false;
    if (!warned) std::fprintf(stderr, "integrator_study: cannot read /proc/loadavg\n");
    warned = true;
  }
  return load;
}

std::string LoadAverageLine() {
  std::ifstream f("/proc/loadavg");
  std::string line;
  if (!std::getline(f, line)) return "unknown (cannot read /proc/loadavg)";
  return line;
}

std::string Machine() {
  std::string model = "unknown CPU";
  std::ifstream f("/proc/cpuinfo");
  for (std::string line; std::getline(f, line);) {
    if (line.rfind("model name", 0) == 0) {
      const std::size_t colon = line.find(':');
      if (colon != std::string::npos) model = line.substr(colon + 2);
      break;
    }
  }
  utsname u{};
  const std::string kernel =
      uname(&u) == 0 ? std::string(u.sysname) + " " + u.release : std::string("unknown kernel");
  return model + ", " + std::to_string(std::thread::hardware_concurrency()) + " CPUs, " + kernel;
}

// The source tree's revision (the tree this binary was configured from; a binary built from an
// older commit of the same tree would be misnamed, so the study should be run right after a build).
std::string SourceRevision() {
  const std::string command =
      std::string("git -C '") + CRANEBENCH_SOURCE_DIR + "' describe --always --dirty 2>/dev/null";
  FILE* p = popen(command.c_str(), "r");
  if (p == nullptr) return "unknown";
  char buf[128] = {};
  std::string out;
  while (std::fgets(buf, sizeof buf, p) != nullptr) out += buf;
  const int status = pclose(p);
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  return status == 0 && !out.empty() ? out : "unknown (not a git checkout)";
}

std::string UtcNow() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  char buf[32] = "unknown";
  if (gmtime_r(&now, &tm) != nullptr) std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string Num(double v, const char* format = "%.6g") {
  if (std::isnan(v)) return "";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

struct Options {
  std::optional<double> duration_s;  // nullopt: the scenario's own
  std::string out;
  int repeat = 3;
  std::vector<std::string> gains = {"paper-saturated", "retuned"};
  std::string filter;
  std::string scenario = "harsh";
  std::string reference = "erk-dp54";  // or "adams"
};

// " --gains A --gains B": the gain sets of the invocation, for the CSV header.
std::string GainsArguments(const Options& options) {
  std::string text;
  for (const std::string& g : options.gains) text += " --gains " + g;
  return text;
}

// The reference integrator: Dormand–Prince 5(4) or CVODE Adams at rtol 1e-12, atol 1e-14. The
// step budget per sample is raised so that the tight tolerance never runs out of steps.
nlohmann::json ReferenceIntegrator(const std::string& name) {
  if (name != "adams") return IntegratorPreset("reference");
  nlohmann::json j = AdamsIntegrator(1e-12, 0);
  j["absolute_tolerance"] = 1e-14;
  j["max_steps_per_interval"] = 1000000;
  return j;
}

// Fills the accuracy fields of `row` from the recorded run and the reference.
void CompareWithReference(const RecordedRun& run, const RecordedRun& ref, Row* row) {
  row->trajectory = CompareTrajectories(*run.trajectory, *ref.trajectory);
  row->metrics = CompareMetrics(run.metrics, ref.metrics);
}

void PrintHeader() {
  std::printf("%-16s %-15s %-28s %9s %9s %9s %9s %9s %9s %9s %10s  %s\n", "law", "gains",
              "candidate", "cpu_s/100s", "steps/smp", "rhs/smp", "max|dx|", "max|dy|", "max|dδ|",
              "max|dθ|", "max_rel_sw", "notes");
}

void PrintRow(const Row& r) {
  std::string notes;
  if (r.status != "ok") notes = r.status + (r.reason.empty() ? "" : " (" + r.reason + ")");
  if (!r.metrics.mismatches.empty()) {
    notes += (notes.empty() ? "" : "; ") + std::string("mismatch (null vs finite):");
    for (const std::string& m : r.metrics.mismatches) notes += " " + m;
  }
  if (!r.identical_to.empty()) {
    notes += std::string(notes.empty() ? "" : "; ") + "identical to " + r.identical_to;
  }
  if (r.status == "unavailable" || r.status == "reference-failed") {
    std::printf("%-16s %-15s %-28s %9s %9s %9s %9s %9s %9s %9s %10s  %s\n", r.law.c_str(),
                r.gains.c_str(), r.candidate.c_str(), "-", "-", "-", "-", "-", "-", "-", "-",
                notes.c_str());
  } else {
    const bool accuracy = r.status == "ok";
    const std::string cpu = r.cpu_s.empty() ? "-" : Num(CpuPer100s(r), "%.3f");
    const auto accuracy_field = [&](double v) { return accuracy ? Num(v, "%.2e") : "-"; };
    std::printf("%-16s %-15s %-28s %9s %9.2f %9.2f %9s %9s %9s %9s %10s  %s\n", r.law.c_str(),
                r.gains.c_str(), r.candidate.c_str(), cpu.c_str(),
                PerSamplePeriod(r.solver.steps, r.samples),
                PerSamplePeriod(r.solver.rhs_evaluations, r.samples),
                accuracy_field(r.trajectory.max_abs[kX]).c_str(),
                accuracy_field(r.trajectory.max_abs[kY]).c_str(),
                accuracy_field(r.trajectory.max_abs[kDelta]).c_str(),
                accuracy_field(r.trajectory.max_abs[kTheta]).c_str(),
                accuracy_field(MaxRelSwing(r)).c_str(), notes.c_str());
  }
  std::fflush(stdout);
}

std::string Csv(const std::vector<Row>& rows, const std::vector<std::string>& header_lines) {
  std::set<std::string> swing_names;
  for (const Row& r : rows) {
    for (const auto& [name, value] : r.metrics.swing) swing_names.insert(name);
  }
  std::ostringstream out;
  for (const std::string& line : header_lines) out << "# " << line << "\n";
  out << "law,gains,candidate,family,status,reason,integrator,load_1min,repeats,"
         "cpu_s_per_100s_median,cpu_s_per_100s_min,cpu_s_per_100s_max,wall_s_per_100s_median,"
         "samples,steps_per_sample,rhs_per_sample,steps,rhs_evaluations,error_test_failures,"
         "nonlinear_convergence_failures,reinits,recovery_reinits,rejected_steps,"
         "max_abs_d_x_m,max_abs_d_y_m,max_abs_d_delta_rad,max_abs_d_theta_rad,"
         "max_rel_swing_change,worst_swing_metric,"
         "max_rel_swing_change_comparable,swing_mismatches,max_rel_other_metric_change,"
         "identical_to";
  for (const std::string& name : swing_names) out << ",rel_" << name;
  out << "\n";
  for (const Row& r : rows) {
    const bool ran = r.status == "ok" || r.status == "failed" || r.status == "nondeterministic";
    const bool accuracy = r.status == "ok";
    const double scale = 100.0 / r.duration_s;
    std::string mismatches;
    for (const std::string& m : r.metrics.mismatches) {
      mismatches += (mismatches.empty() ? "" : ";") + m;
    }
    out << CsvField(r.law) << ',' << CsvField(r.gains) << ',' << CsvField(r.candidate) << ','
        << CsvField(r.family) << ',' << r.status << ',' << CsvField(r.reason) << ','
        << CsvField(r.integrator_json) << ',' << Num(r.load_1min, "%.2f") << ',' << r.repeats;
    if (ran) {
      out << ',' << Num(Median(r.cpu_s) * scale) << ',' << Num(Min(r.cpu_s) * scale) << ','
          << Num(Max(r.cpu_s) * scale) << ',' << Num(Median(r.wall_s) * scale) << ',' << r.samples
          << ',' << Num(PerSamplePeriod(r.solver.steps, r.samples)) << ','
          << Num(PerSamplePeriod(r.solver.rhs_evaluations, r.samples)) << ',' << r.solver.steps
          << ',' << r.solver.rhs_evaluations << ',' << r.solver.error_test_failures << ','
          << r.solver.nonlinear_convergence_failures << ',' << r.solver.reinits << ','
          << r.solver.recovery_reinits << ','
          << (r.rejected_steps ? std::to_string(*r.rejected_steps) : "");
    } else {
      out << std::string(14, ',');
    }
    if (accuracy) {
      for (int i : {kX, kY, kDelta, kTheta}) out << ',' << Num(r.trajectory.max_abs[i]);
      out << ',' << Num(MaxRelSwing(r)) << ',' << CsvField(r.metrics.worst_swing_metric) << ','
          << Num(r.metrics.max_swing_comparable) << ',' << CsvField(mismatches) << ','
          << Num(r.metrics.max_other) << ',' << CsvField(r.identical_to);
      for (const std::string& name : swing_names) {
        const auto it = r.metrics.swing.find(name);
        out << ','
            << (it == r.metrics.swing.end() ? ""
                : it->second                ? Num(*it->second)
                                            : "mismatch");
      }
    } else {
      out << std::string(10 + swing_names.size(), ',');
    }
    out << "\n";
  }
  return out.str();
}

// Cost runs: unrecorded (no sink, as BM_Run100s), timed with the thread's CPU clock. Each must
// reproduce the recorded run's solver statistics exactly (the simulation is deterministic); a
// difference marks the row "nondeterministic".
void TimeRuns(const HarshSetup& setup, ControlLaw law, int repeat, Row* row) {
  const ClosedLoopProblem problem = setup.Problem(law);
  for (int i = 0; i < repeat; ++i) {
    const double cpu0 = ThreadCpuSeconds();
    const RunOutcome o = RunClosedLoop(problem, nullptr);
    const double cpu1 = ThreadCpuSeconds();
    row->cpu_s.push_back(cpu1 - cpu0);
    row->wall_s.push_back(o.wall_time_s);
    if (o.status != RunStatus::kOk || o.solver.steps != row->solver.steps ||
        o.solver.rhs_evaluations != row->solver.rhs_evaluations) {
      row->status = "nondeterministic";
      row->reason = "an unrecorded repeat differs from the recorded run (steps " +
                    std::to_string(o.solver.steps) + " vs " + std::to_string(row->solver.steps) +
                    ")";
    }
  }
  row->repeats = repeat;
}

// The built-in laws of the law table in index order (the sliding-mode laws), then passive as a
// control: the order of the rows.
std::vector<ControlLaw> StudiedLaws() {
  std::vector<ControlLaw> laws;
  for (int i = 0; i < ControlLaw::kBuiltInLaws; ++i) {
    const ControlLaw law = ControlLaw::FromIndex(i);
    if (law != ControlLaw::kPassive) laws.push_back(law);
  }
  laws.push_back(ControlLaw::kPassive);
  return laws;
}

// The candidates whose name contains `filter` (every one for an empty filter), in table order.
std::vector<Candidate> SelectedCandidates(const std::string& filter) {
  std::vector<Candidate> candidates;
  for (const Candidate& c : Candidates()) {
    if (filter.empty() || c.name.find(filter) != std::string::npos) candidates.push_back(c);
  }
  return candidates;
}

// The header of the printout and of the CSV: the invocation, where and when it ran, and what the
// columns measure.
std::vector<std::string> HeaderLines(const Options& options) {
  return {
      "cranebench_integrator_study --scenario " + options.scenario +
          (options.duration_s ? " --duration " + Num(*options.duration_s) : "") + " --reference " +
          options.reference + " --repeat " + std::to_string(options.repeat) +
          GainsArguments(options) +
          (options.filter.empty() ? "" : " --filter '" + options.filter + "'"),
      "source: " + SourceRevision() + ", started " + UtcNow(), "machine: " + Machine(),
      "load average at start: " + LoadAverageLine(),
      // The shipped file by name, not by path: a header names no folder of the machine it ran on.
      "scenario: scenarios/" + options.scenario +
          ".json (shipped); reference: " + ReferenceIntegrator(options.reference).dump(),
      "cost: CPU time of the study's thread per unrecorded run (no sink), median of the repeats, "
      "scaled to a 100 s run; steps and RHS evaluations per sample period (samples - 1)",
      "accuracy: max |d x|, |d y|, |d delta|, |d theta| over every sample; relative change "
      "|a-r|/|r| of each swing metric (w<i>.*); null vs finite = mismatch "
      "(max_rel_swing_change = inf)"};
}

// One law on one gain set: the reference run every candidate is compared with, and the signature
// of each candidate run so far (for identical_to).
struct LawStudy {
  ControlLaw law;
  std::string gains;
  RecordedRun ref;
  bool ref_ok = false;
  double duration_s = 0.0;
  std::vector<std::pair<std::uint64_t, std::string>> signatures;
};

// The first earlier candidate of `study` whose run has the same trajectory and solver counts as
// `run` ("" when none); then records the signature of `run` under `candidate`.
std::string IdenticalTo(const RecordedRun& run, const std::string& candidate, LawStudy& study) {
  const std::uint64_t signature = run.trajectory->hash() ^
                                  static_cast<std::uint64_t>(run.outcome.solver.steps) * 31 ^
                                  static_cast<std::uint64_t>(run.outcome.solver.rhs_evaluations);
  std::string identical_to;
  for (const auto& [s, name] : study.signatures) {
    if (s == signature) {
      identical_to = name;
      break;
    }
  }
  study.signatures.emplace_back(signature, candidate);
  return identical_to;
}

// The row of candidate `c` (loaded as `loaded`) in `study`: unavailable, reference-failed, or its
// recorded run against the reference and then, for a complete run, its cost.
Row CandidateRow(const Candidate& c, const HarshAttempt& loaded, int repeat, LawStudy& study) {
  Row row;
  row.law = std::string(ControlLawName(study.law));
  row.gains = study.gains;
  row.candidate = c.name;
  row.family = c.family;
  row.integrator_json = c.integrator.dump();
  row.duration_s = study.duration_s;
  row.load_1min = LoadAverage1();
  if (!loaded.setup) {
    row.status = "unavailable";
    row.reason = loaded.unavailable;
    return row;
  }
  if (!study.ref_ok) {
    row.status = "reference-failed";
    row.reason = study.ref.outcome.reason;
    return row;
  }
  const RecordedRun run = RecordRun(*loaded.setup, study.law);
  row.samples = run.outcome.samples;
  row.solver = run.outcome.solver;
  row.rejected_steps = RejectedSteps(run.outcome.solver);
  row.status = run.outcome.status == RunStatus::kOk ? "ok" : "failed";
  row.reason = run.outcome.reason;
  if (row.status == "ok") {
    CompareWithReference(run, study.ref, &row);
    row.identical_to = IdenticalTo(run, c.name, study);
  }
  // A failed run has no cost per 100 s (it stopped early); only complete runs are timed.
  if (row.status == "ok") TimeRuns(*loaded.setup, study.law, repeat, &row);
  return row;
}

// Every law with every candidate on gain set `gains`, each row printed as it is done.
void StudyGainSet(const Options& options, const std::string& gains,
                  const std::vector<Candidate>& candidates, std::vector<Row>& rows) {
  HarshRequest base;
  base.scenario = options.scenario;
  base.gains = gains;
  base.duration_s = options.duration_s;
  // Load every candidate once per gain set (outside any timing): the law does not change it.
  std::vector<HarshAttempt> loaded;
  for (const Candidate& c : candidates) {
    HarshRequest request = base;
    request.integrator = c.integrator;
    loaded.push_back(TryLoadHarsh(request));
  }
  HarshRequest reference_request = base;
  reference_request.integrator = ReferenceIntegrator(options.reference);
  const HarshSetup reference_setup = LoadHarsh(reference_request);
  for (ControlLaw law : StudiedLaws()) {
    LawStudy study;
    study.law = law;
    study.gains = gains;
    study.ref = RecordRun(reference_setup, law);
    study.ref_ok = study.ref.outcome.status == RunStatus::kOk;
    study.duration_s = reference_setup.scenario.simulation.duration_s;
    if (!study.ref_ok) {
      std::fprintf(stderr, "integrator_study: reference run of %s/%s failed: %s\n",
                   std::string(ControlLawName(law)).c_str(), gains.c_str(),
                   study.ref.outcome.reason.c_str());
    }
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      Row row = CandidateRow(candidates[i], loaded[i], options.repeat, study);
      PrintRow(row);
      rows.push_back(std::move(row));
    }
  }
}

int Run(const Options& options) {
  const std::vector<Candidate> candidates = SelectedCandidates(options.filter);
  std::vector<std::string> header = HeaderLines(options);
  for (const std::string& line : header) std::printf("# %s\n", line.c_str());
  PrintHeader();

  std::vector<Row> rows;
  for (const std::string& gains : options.gains) StudyGainSet(options, gains, candidates, rows);
  header.push_back("load average at end: " + LoadAverageLine() + ", finished " + UtcNow());
  std::printf("# %s\n", header.back().c_str());
  if (!options.out.empty()) {
    WriteFileAtomically(options.out, Csv(rows, header));
    std::printf("# wrote %s (%zu rows)\n", options.out.c_str(), rows.size());
  }
  return 0;
}

}  // namespace
}  // namespace cranebench::bench

int main(int argc, char** argv) {
  cranebench::bench::Options options;
  CLI::App app{"Integrator study: cost and accuracy of each integrator candidate on a scenario"};
  app.add_option("--scenario", options.scenario, "Shipped scenario name (default harsh)");
  app.add_option("--duration", options.duration_s,
                 "Simulated seconds per run (default: the scenario's own)")
      ->check(CLI::PositiveNumber);
  app.add_option("--reference", options.reference,
                 "Reference integrator at rtol 1e-12: erk-dp54 (default) or adams")
      ->check(CLI::IsMember({"erk-dp54", "adams"}));
  app.add_option("--out", options.out, "CSV file (one row per law x gains x candidate)");
  app.add_option("--repeat", options.repeat, "Unrecorded runs per candidate for the CPU median")
      ->check(CLI::Range(1, 1000));
  app.add_option("--gains", options.gains, "Shipped gain sets (default: paper-saturated retuned)");
  app.add_option("--filter", options.filter, "Only the candidates whose name contains this text");
  CLI11_PARSE(app, argc, argv);
  try {
    if (!options.out.empty()) {
      // Fail before hours of runs, not after: the directory must exist or be creatable.
      const std::filesystem::path parent = std::filesystem::path(options.out).parent_path();
      std::error_code ec;
      if (!parent.empty()) std::filesystem::create_directories(parent, ec);
      if (ec) {
        std::fprintf(stderr, "integrator_study: cannot create '%s': %s\n", parent.c_str(),
                     ec.message().c_str());
        return 2;
      }
    }
    return cranebench::bench::Run(options);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "integrator_study: error: %s\n", e.what());
    return 2;
  }
}
