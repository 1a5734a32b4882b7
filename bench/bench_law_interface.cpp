// The cost of the law interface (include/cranebench/law.h, controllers/law_run.hpp; issue "any
// law", item 7): a step of the Ngo–Hong SMC through LawRun as the built-in law against the same
// step through the C interface, by the C twin examples/laws/ngo_hong_smc.c loaded from its library
// (the same forces to the bit), on the same inputs; and whole 100 s harsh runs of both. Any law
// library can be timed the same way, by path:
//   CRANEBENCH_BENCH_LAW=/path/a.so:/path/b.so build/bench/cranebench_bench --benchmark_filter=Law
// Unset or empty: the ngo-hong-smc-c.so built with this tree (CRANEBENCH_BENCH_DEFAULT_LAW, from
// bench/CMakeLists.txt). The libraries are registered by file name before the benchmarks run and
// loaded when the first of their benchmarks runs; one that does not load skips its benchmarks
// with the loader's reason.
//
// BM_LawRunStep/<law>: one LawRun::Step per iteration, `ngo-hong-smc` (built in: the law table's
// step, a ControllerMemory) or a library's file name (its C step behind the host's conversions:
// the measurement and the reference copied into the header's structs, the force preset to NaN,
// the ControlOutput rebuilt). The inputs are the ring below, and for a fair comparison both laws
// start from the same memory and step sequentially: each benchmark builds one LawRun (its init:
// the law's initial memory, the one the recorded run started from) outside the timed loop and
// steps it over the ring in order, so each step starts from the memory its previous step left, as
// in a run (at the wrap from 4.095 s back to 0 s the memory is carried on, for both). No
// CraneAngles are passed, to either: in the closed loop a built-in law reuses the plant model's
// sines and cosines when the measured angles are the true ones, which the interface has no way to
// hand to a loaded law, so that saving is in BM_LawRun100s's difference but not in this one.
//
// BM_LawRawStep/<law>: the library's step called directly on the ring already converted to the
// header's structs, its memory initialised as LawRun does (what examples/laws/bench_law.cpp
// times). BM_LawRunStep minus this is the host's side of the interface; this minus
// BM_LawRunStep/ngo-hong-smc is the twin's own code against the built-in law's (C99 against
// C++/Eigen: the same arithmetic, compiled differently).
//
// The ring: kRingSize consecutive samples (t = 0 … 4.095 s, the saturated transient from the harsh
// initial swing included) of one closed loop of scenarios/harsh.json with `paper-saturated` gains
// under the built-in `ngo-hong-smc`, recorded once per process through the project's loader
// (bench/harsh_setup.hpp): what the law measured and the reference it was handed. Before any
// timing, LawRun of the built-in law and LawRun of a library named `ngo-hong-smc-c` are each
// stepped once over the whole ring from their initial memory and must reproduce the recorded
// commands bit for bit, or their benchmarks refuse to run: both then do exactly the work of that
// run's steps. Another library's law is only stepped on the same inputs (its forces are not fed
// back: the trajectory stays the SMC's).
//
// BM_LawRun100s/<law>/<gains>/<method>: one whole 100 s harsh run per iteration, RunClosedLoop
// with no sink, as BM_Run100s (bench_kernels.cpp) times it, for `ngo-hong-smc` and each library,
// with the gain sets of BM_Run100s and its methods `erk-dp54` (the fast path, where the law's step
// is the largest share of a run) and `adams` (the scenario's own). The loaded law runs in this
// process, called directly: `cranebench run` runs a loaded law isolated in a worker process by
// default (--no-isolate to opt out), and what that adds per run is measured separately
// (docs/performance.md, "Isolation cost"). A library's gains are its section of the gain set, or
// its defaults, as `cranebench run` gives them; `ngo-hong-smc-c`, when the gain set has no section
// for it (the shipped ones have none), takes the built-in law's values of its keys, so that the
// two runs are the same run (then rhs_per_sample is the same too).
//
// Counters: time_per_step (CPU time per step, printed as e.g. "130ns"), allocs_per_step (calls of
// C++ operator new in the timed loop, bench/operator_new_count.hpp: must be 0; a malloc inside a
// C law would not be counted, and law.h forbids it), and for the runs allocs_per_run and
// rhs_per_sample.
//
// What these measured on the shared 2-vCPU VM (docs/performance.md, "The law interface's cost"):
// the twin's step through the interface 3–6 ns *faster* than the built-in law's, a difference of
// the order of the spread of the repetitions (both ≈ 105–111 ns), so no measurable cost; the
// host's conversions ≈ 3 ns; whole runs within 0.998–1.041 of the built-in law's CPU time.
#include <benchmark/benchmark.h>
#include <stdlib.h>  // mkdtemp

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench/harsh_setup.hpp"
#include "bench/operator_new_count.hpp"
#include "controllers/controller.hpp"
#include "controllers/law_run.hpp"
#include "controllers/plugin_law.hpp"
#include "controllers/reference.hpp"
#include "cranebench/law.h"
#include "sim/closed_loop.hpp"

#ifndef CRANEBENCH_BENCH_DEFAULT_LAW
#error "CRANEBENCH_BENCH_DEFAULT_LAW: the path of ngo-hong-smc-c.so (bench/CMakeLists.txt)"
#endif

namespace cranebench {
namespace {

namespace fs = std::filesystem;
using bench::OperatorNewCalls;

constexpr std::size_t kRingSize = 4096;  // a power of two: the index wraps with a mask
static_assert((kRingSize & (kRingSize - 1)) == 0);
constexpr double kRecordDuration_s = 5.0;  // ≥ kRingSize samples at T_s = 1 ms
constexpr std::string_view kTwinName = "ngo-hong-smc-c";

bool SameBits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

// ---- the law libraries: CRANEBENCH_BENCH_LAW, or the twin built with this tree ----

struct LibraryArg {
  std::string path;
  bool built_here = false;  // the default: this tree's build output
};

std::vector<LibraryArg> LibraryArgs() {
  std::vector<LibraryArg> args;
  const char* env = std::getenv("CRANEBENCH_BENCH_LAW");
  const std::string list = env != nullptr ? env : "";
  std::size_t begin = 0;
  while (begin <= list.size()) {
    const std::size_t end = std::min(list.find(':', begin), list.size());
    if (end > begin) args.push_back({list.substr(begin, end - begin), false});
    begin = end + 1;
  }
  if (args.empty()) args.push_back({CRANEBENCH_BENCH_DEFAULT_LAW, true});
  return args;
}

// The folder the default library is copied to: the loader refuses a library in a folder that
// others than its owner can write (controllers/plugin_law.hpp), and the build tree's folders are
// whatever the checkout's umask made them. 0700 (mkdtemp), removed at exit.
class PrivateFolder {
 public:
  PrivateFolder() {
    std::string pattern = (fs::temp_directory_path() / "cranebench-bench-XXXXXX").string();
    if (mkdtemp(pattern.data()) != nullptr) path_ = pattern;
  }
  PrivateFolder(const PrivateFolder&) = delete;
  PrivateFolder& operator=(const PrivateFolder&) = delete;
  ~PrivateFolder() {
    std::error_code ignored;
    if (!path_.empty()) fs::remove_all(path_, ignored);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

struct LoadedLaw {
  ControlLaw law;
  std::string error;  // non-empty: not loaded, its benchmarks skip with this
};

// Loaded on first use (outside any timed region) and kept: a law stays loaded for the process.
// A path from CRANEBENCH_BENCH_LAW is loaded as given, with the loader's checks, as
// `cranebench run --controllers PATH` loads it; the default is copied to a PrivateFolder first.
const LoadedLaw& Load(const LibraryArg& arg) {
  static std::map<std::string, LoadedLaw> loaded;
  const auto found = loaded.find(arg.path);
  if (found != loaded.end()) return found->second;
  LoadedLaw& result = loaded[arg.path];
  std::string path = arg.path;
  if (arg.built_here) {
    static const PrivateFolder folder;
    std::error_code error;
    const fs::path copy = folder.path() / fs::path(arg.path).filename();
    if (folder.path().empty() ||
        !fs::copy_file(arg.path, copy, fs::copy_options::overwrite_existing, error)) {
      result.error = "cannot copy " + arg.path + " to a private folder under " +
                     fs::temp_directory_path().string() + ": " + error.message();
      return result;
    }
    fs::permissions(copy, fs::perms(0755), error);
    path = copy.string();
  }
  std::string reason;
  try {
    if (!ResolveControlLaw(path, {}, &result.law, &reason)) result.error = reason;
  } catch (const std::exception& e) {
    result.error = e.what();
  }
  if (result.error.empty() && LawOf(result.law).plugin == nullptr) {
    result.error = path + " names the built-in law '" + std::string(ControlLawName(result.law)) +
                   "', not a library";
  }
  return result;
}

// A law's gain vector for `setup`'s gain set: its section, or its defaults (GainSet::LawGainsOf),
// but for the twin without a section: the built-in law's values of its keys (all per axis), so
// that it runs the built-in law's gains. Empty for a built-in law.
std::vector<double> LawGainsFor(const bench::HarshSetup& setup, ControlLaw law,
                                std::string* error) {
  const PluginLaw* plugin = LawOf(law).plugin;
  if (plugin == nullptr) return {};
  const std::string_view name = LawOf(law).name;
  if (name != kTwinName || setup.gains.law_gains.contains(name)) {
    return setup.gains.LawGainsOf(law);
  }
  const ControllerGains& g = setup.gains.gains;
  const std::pair<std::string_view, Vec2> builtin[] = {{"lambda1", g.surface.lambda1},
                                                       {"lambda2", g.surface.lambda2},
                                                       {"lambda3", g.surface.lambda3},
                                                       {"k_smc_N", g.k_smc_N},
                                                       {"boundary_layer", g.boundary_layer}};
  std::vector<double> values = plugin->default_gains;
  for (const PluginField& f : plugin->fields) {
    const auto* match = std::find_if(std::begin(builtin), std::end(builtin),
                                     [&](const auto& b) { return b.first == f.spec.key; });
    if (match == std::end(builtin) || !f.per_axis) {
      *error = "'" + std::string(name) + "' has a gain '" + std::string(f.spec.key) +
               "' that is not a per-axis gain of ngo-hong-smc";
      return {};
    }
    values[f.slot] = match->second[0];
    values[f.slot + 1] = match->second[1];
  }
  if (!g.include_reference_acceleration) {
    *error = "the gain set turns include_reference_acceleration off; the twin always has it on";
    return {};
  }
  return values;
}

// ---- the ring ----

struct RingEntry {
  Measurement measurement;
  ReferenceSample reference;  // what the law was handed (mapped through the measured attitude)
  Vec2 u_cmd = Vec2::Zero();  // the built-in law's command at this sample, recorded
};

class StoreSamples : public SampleSink {
 public:
  void OnSample(const SampleRecord& record) override { samples_.push_back(record); }
  const std::vector<SampleRecord>& samples() const { return samples_; }

 private:
  std::vector<SampleRecord> samples_;
};

class Ring {
 public:
  Ring() {
    try {
      bench::HarshRequest request;
      request.gains = "paper-saturated";
      request.duration_s = kRecordDuration_s;
      setup_ = bench::LoadHarsh(request);
      const ClosedLoopProblem problem = setup_->Problem(ControlLaw::kNgoHongSmc);
      gains_ = problem.gains;
      StoreSamples sink;
      const RunOutcome outcome = RunClosedLoop(problem, &sink);
      const std::vector<SampleRecord>& rec = sink.samples();
      if (outcome.status != RunStatus::kOk || rec.size() < kRingSize) {
        error_ = "ngo-hong-smc: recording run failed: " + outcome.reason;
        return;
      }
      entries_.resize(kRingSize);
      for (std::size_t k = 0; k < kRingSize; ++k) {
        const SampleRecord& r = rec[k];
        RingEntry& e = entries_[k];
        e.measurement = r.measured;
        // As the closed loop hands it to the law (sim/closed_loop.cpp).
        e.reference = problem.sensors.ship_noise_std_rad > 0.0
                          ? EvaluateReference(problem.reference, gains_.nominal.crane_height_m, r.t,
                                              r.measured.ship)
                          : r.reference;
        e.u_cmd = r.control.u_cmd;
      }
    } catch (const std::exception& e) {
      error_ = std::string("cannot record harsh.json: ") + e.what();
      return;
    }
    // The built-in law through LawRun must replay the record.
    LawRun run(ControlLaw::kNgoHongSmc, gains_);
    error_ = ReplayError(&run, "ngo-hong-smc");
  }

  const std::string& error() const { return error_; }
  const std::vector<RingEntry>& entries() const { return entries_; }
  const ControllerGains& gains() const { return gains_; }
  const bench::HarshSetup& setup() const { return *setup_; }

  // "" when stepping `run` over the ring from its initial memory gives the recorded commands bit
  // for bit; else where it first differs.
  std::string ReplayError(LawRun* run, const std::string& name) const {
    if (!run->ok()) return name + ": " + run->error();
    for (std::size_t k = 0; k < kRingSize; ++k) {
      const RingEntry& e = entries_[k];
      ControlOutput out;
      if (!run->Step(e.measurement, e.reference, nullptr, &out)) return run->error();
      if (!SameBits(out.u_cmd[0], e.u_cmd[0]) || !SameBits(out.u_cmd[1], e.u_cmd[1])) {
        return name + ": its command differs from the recorded ngo-hong-smc run at t = " +
               std::to_string(e.measurement.t) + " s";
      }
    }
    return "";
  }

 private:
  std::optional<bench::HarshSetup> setup_;
  ControllerGains gains_;
  std::vector<RingEntry> entries_;
  std::string error_;
};

// Built on first use (outside any timed region), once per process.
const Ring* RingOrSkip(benchmark::State& state) {
  static const Ring ring;
  if (!ring.error().empty()) {
    state.SkipWithError(ring.error().c_str());
    return nullptr;
  }
  return &ring;
}

// A library's law with its gains on the ring (the twin's replay checked), or nullopt after
// marking the benchmark skipped.
std::optional<std::pair<ControlLaw, std::vector<double>>> LibraryOrSkip(benchmark::State& state,
                                                                        const Ring& ring,
                                                                        const LibraryArg& arg) {
  const LoadedLaw& loaded = Load(arg);
  std::string error = loaded.error;
  std::vector<double> gains;
  if (error.empty()) gains = LawGainsFor(ring.setup(), loaded.law, &error);
  if (error.empty() && LawOf(loaded.law).name == kTwinName) {
    LawRun replay(loaded.law, ring.gains(), gains);
    error = ring.ReplayError(&replay, std::string(kTwinName));
  }
  if (!error.empty()) {
    state.SkipWithError(error.c_str());
    return std::nullopt;
  }
  return std::make_pair(loaded.law, std::move(gains));
}

void ReportPerStep(benchmark::State& state, long operator_new_calls) {
  const double steps = static_cast<double>(state.iterations());
  state.SetItemsProcessed(state.iterations());
  state.counters["time_per_step"] =
      benchmark::Counter(steps, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["allocs_per_step"] =
      benchmark::Counter(static_cast<double>(operator_new_calls) / steps);
}

void StepOverRing(benchmark::State& state, const Ring& ring, LawRun* run) {
  if (!run->ok()) {
    state.SkipWithError(run->error().c_str());
    return;
  }
  const std::vector<RingEntry>& entries = ring.entries();
  const long new_calls = OperatorNewCalls();
  std::size_t i = 0;
  for (auto _ : state) {
    const RingEntry& e = entries[i];
    ControlOutput out;
    const bool ok = run->Step(e.measurement, e.reference, nullptr, &out);
    benchmark::DoNotOptimize(ok);
    benchmark::DoNotOptimize(out);
    i = (i + 1) & (kRingSize - 1);
  }
  const long calls = OperatorNewCalls() - new_calls;  // before the counters allocate
  ReportPerStep(state, calls);
}

void BM_LawRunStepBuiltIn(benchmark::State& state) {
  const Ring* ring = RingOrSkip(state);
  if (ring == nullptr) return;
  LawRun run(ControlLaw::kNgoHongSmc, ring->gains());
  StepOverRing(state, *ring, &run);
}

void BM_LawRunStepLibrary(benchmark::State& state, const LibraryArg& arg) {
  const Ring* ring = RingOrSkip(state);
  if (ring == nullptr) return;
  const auto law = LibraryOrSkip(state, *ring, arg);
  if (!law) return;
  LawRun run(law->first, ring->gains(), law->second);
  StepOverRing(state, *ring, &run);
}

void BM_LawRawStep(benchmark::State& state, const LibraryArg& arg) {
  const Ring* ring = RingOrSkip(state);
  if (ring == nullptr) return;
  const auto law = LibraryOrSkip(state, *ring, arg);
  if (!law) return;
  const PluginLaw& plugin = *LawOf(law->first).plugin;
  const cranebench_law& api = *plugin.api;
  const std::vector<double>& gains = law->second;
  // The ring in the header's structs, converted here, outside the timed loop.
  std::vector<cranebench_measurement> measurements(kRingSize);
  std::vector<cranebench_reference> references(kRingSize);
  for (std::size_t k = 0; k < kRingSize; ++k) {
    measurements[k] = ToLawMeasurement(ring->entries()[k].measurement);
    references[k] = ToLawReference(ring->entries()[k].reference);
  }
  // The memory as LawRun prepares it: zeroed, aligned for any type, through init.
  const std::size_t words =
      (plugin.memory_size + sizeof(std::max_align_t) - 1) / sizeof(std::max_align_t);
  std::unique_ptr<std::max_align_t[]> memory(new std::max_align_t[words + 1]());
  cranebench_init_args args;
  args.gains = gains.data();
  args.gain_count = static_cast<std::uint32_t>(gains.size());
  args.nominal = ToLawCrane(ring->gains().nominal);
  args.sample_period_s = ring->gains().sample_period_s;
  args.force_limit_N = ring->gains().force_limit_N;
  char message[512] = "";
  if (api.init(&args, memory.get(), message, sizeof message) != CRANEBENCH_OK) {
    state.SkipWithError(message);
    return;
  }
  std::vector<double> signals(plugin.signal_values, 0.0);
  cranebench_output out;
  out.signals = signals.data();
  out.message = message;
  out.message_size = sizeof message;
  const long new_calls = OperatorNewCalls();
  std::size_t i = 0;
  for (auto _ : state) {
    const int status = api.step(memory.get(), gains.data(), &measurements[i], &references[i], &out);
    benchmark::DoNotOptimize(status);
    benchmark::DoNotOptimize(out);
    i = (i + 1) & (kRingSize - 1);
  }
  const long calls = OperatorNewCalls() - new_calls;
  ReportPerStep(state, calls);
}

// ---- whole runs ----

void TimeRuns(benchmark::State& state, const ClosedLoopProblem& problem) {
  long samples = 0, rhs = 0;
  const long new_calls = OperatorNewCalls();
  for (auto _ : state) {
    const RunOutcome outcome = RunClosedLoop(problem, nullptr);
    if (outcome.status != RunStatus::kOk) {
      state.SkipWithError(("closed loop failed: " + outcome.reason).c_str());
      return;
    }
    samples += outcome.samples;
    rhs += outcome.solver.rhs_evaluations;
    benchmark::DoNotOptimize(outcome);
  }
  const long calls = OperatorNewCalls() - new_calls;
  state.counters["allocs_per_run"] =
      benchmark::Counter(static_cast<double>(calls), benchmark::Counter::kAvgIterations);
  state.counters["rhs_per_sample"] = benchmark::Counter(bench::PerSamplePeriod(rhs, samples));
}

// The harsh set-up of `request` for the run, or nullopt after marking the benchmark skipped.
std::optional<bench::HarshSetup> SetupOrSkip(benchmark::State& state,
                                             const bench::HarshRequest& request) {
  try {
    bench::HarshAttempt attempt = bench::TryLoadHarsh(request);
    if (!attempt.setup) state.SkipWithError(("unavailable: " + attempt.unavailable).c_str());
    return std::move(attempt.setup);
  } catch (const std::exception& e) {
    state.SkipWithError((std::string("set-up failed: ") + e.what()).c_str());
    return std::nullopt;
  }
}

void BM_LawRun100sBuiltIn(benchmark::State& state, const bench::HarshRequest& request) {
  const std::optional<bench::HarshSetup> setup = SetupOrSkip(state, request);
  if (!setup) return;
  TimeRuns(state, setup->Problem(ControlLaw::kNgoHongSmc));
}

void BM_LawRun100sLibrary(benchmark::State& state, const LibraryArg& arg,
                          const bench::HarshRequest& request) {
  const LoadedLaw& loaded = Load(arg);
  if (!loaded.error.empty()) {
    state.SkipWithError(loaded.error.c_str());
    return;
  }
  const std::optional<bench::HarshSetup> setup = SetupOrSkip(state, request);
  if (!setup) return;
  ClosedLoopProblem problem = setup->Problem(loaded.law);
  std::string error;
  problem.law_gains = LawGainsFor(*setup, loaded.law, &error);
  if (!error.empty()) {
    state.SkipWithError(error.c_str());
    return;
  }
  TimeRuns(state, problem);
}

// The methods of BM_Run100s (bench_kernels.cpp) this file runs.
struct RunMethod {
  const char* name;
  nlohmann::json integrator;  // null: the scenario's own
};

[[maybe_unused]] const bool kRegistered = [] {
  static const std::vector<LibraryArg> libraries = LibraryArgs();
  benchmark::RegisterBenchmark("BM_LawRunStep/ngo-hong-smc", BM_LawRunStepBuiltIn)
      ->Unit(benchmark::kNanosecond);
  for (const LibraryArg& arg : libraries) {
    const std::string stem = fs::path(arg.path).stem().string();
    benchmark::RegisterBenchmark(("BM_LawRunStep/" + stem).c_str(), BM_LawRunStepLibrary, arg)
        ->Unit(benchmark::kNanosecond);
    benchmark::RegisterBenchmark(("BM_LawRawStep/" + stem).c_str(), BM_LawRawStep, arg)
        ->Unit(benchmark::kNanosecond);
  }
  // One iteration per repetition, as BM_Run100s: --benchmark_repetitions gives the spread.
  const std::vector<RunMethod> methods = {
      {"erk-dp54", bench::ExplicitRkIntegrator("erk", bench::kDormandPrince54, 1e-6)},
      {"adams", nullptr}};
  for (const char* gains : {"paper-saturated", "retuned"}) {
    for (const RunMethod& method : methods) {
      bench::HarshRequest request;
      request.gains = gains;
      request.duration_s = 100.0;
      request.integrator = method.integrator;
      const std::string tail = std::string("/") + gains + "/" + method.name;
      benchmark::RegisterBenchmark(("BM_LawRun100s/ngo-hong-smc" + tail).c_str(),
                                   BM_LawRun100sBuiltIn, request)
          ->Unit(benchmark::kMillisecond)
          ->Iterations(1);
      for (const LibraryArg& arg : libraries) {
        const std::string stem = fs::path(arg.path).stem().string();
        benchmark::RegisterBenchmark(("BM_LawRun100s/" + stem + tail).c_str(), BM_LawRun100sLibrary,
                                     arg, request)
            ->Unit(benchmark::kMillisecond)
            ->Iterations(1);
      }
    }
  }
  return true;
}();

}  // namespace
}  // namespace cranebench
