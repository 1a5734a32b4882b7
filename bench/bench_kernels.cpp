// Google Benchmark kernels of docs/design.md#performance-goals: the control-law step against the 1
// ms sample period (goal ≤ 1 µs per step on the 2-core target machine), the pieces it is made of,
// the plant right-hand side, one simulated second of the whole closed loop, and whole 100 s runs
// per law, gain set and integrator. bench/README.md lists what each one measures and the numbers
// measured.
//
// Every configuration is scenarios/harsh.json (true payload 1.4 kg, rope 0.2 m, Sea State 3 ship,
// large initial swing, impact at 50 s) with a shipped gain set, loaded through the project's own
// loader (bench/harsh_setup.hpp), so nothing here restates the scenario's numbers.
//
// Inputs of the kernels: a ring of kRingSize realistic states, recorded once per process from a
// real closed loop on harsh.json with `paper-saturated` gains (u_max = 50 N, K* ≥ 0), shortened to
// 10 s, the scenario's integrator. Every iteration takes the next entry of the ring, so no input is
// constant and no work can be hoisted out of the timed loop; every output goes through
// benchmark::DoNotOptimize.
//
// Each law's ring is recorded under that law and carries the controller memory (K*, ∫σ) the law
// held at that sample. The memory is rebuilt by replaying the law over the whole record, and the
// replay must reproduce the recorded commands and references bit for bit, or the benchmarks refuse
// to run: one iteration of BM_ControllerStep is exactly the controller's work at one sample of that
// run, not a cached or synthetic result.
//
// Counters: time_per_step (per control step / plant evaluation / closed-loop sample; printed as
// e.g. "325ns"), items/s (the same as a rate), allocs_per_step (C++ operator new calls per step
// inside the timed loop: docs/design.md#performance-goals wants none in the control kernel) and,
// for the closed loop, allocs_per_run and rhs_per_step (BM_ClosedLoopSecond) or rhs_per_sample and
// steps_per_sample (BM_Run100s). malloc called from C code (CVODE) is not counted.
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench/harsh_setup.hpp"
#include "bench/operator_new_count.hpp"
#include "controllers/controller.hpp"
#include "controllers/law_table.hpp"
#include "controllers/reference.hpp"
#include "controllers/sliding_mode.hpp"
#include "plant/crane_model.hpp"
#include "plant/plant.hpp"
#include "plant/ship_motion.hpp"
#include "sim/closed_loop.hpp"

namespace cranebench {
namespace {

constexpr std::size_t kRingSize = 4096;  // a power of two: the index wraps with a mask
static_assert((kRingSize & (kRingSize - 1)) == 0);
constexpr double kRecordDuration_s = 10.0;

// The built-in laws of the law table (controllers/law_table.hpp), in index order: the order of the
// benchmark names, and rings_[i] is the ring of the law of index i (Fixture::ring).
constexpr std::array<ControlLaw, ControlLaw::kBuiltInLaws> kLaws = [] {
  std::array<ControlLaw, ControlLaw::kBuiltInLaws> laws;
  for (int i = 0; i < ControlLaw::kBuiltInLaws; ++i) {
    laws[static_cast<std::size_t>(i)] = ControlLaw::FromIndex(i);
  }
  return laws;
}();

// The count of the global operator new's calls (bench/operator_new_count.hpp).
using bench::OperatorNewCalls;

// One recorded sample instant: what the controller measured, the reference it tracked, the memory
// it held before its step, and the force the plant then saw.
struct RingEntry {
  Measurement measurement;
  ReferenceSample reference;
  ControllerMemory memory;
  Vec8 state = Vec8::Zero();  // y = [q; q̇] for the plant right-hand side
  Vec2 u_applied = Vec2::Zero();
};

struct ControllerRing {
  std::vector<RingEntry> entries;  // kRingSize entries spread evenly over the record
  std::string error;               // non-empty: the record or its replay failed; benchmarks skip
};

class StoreSamples : public SampleSink {
 public:
  explicit StoreSamples(std::size_t expected) { samples_.reserve(expected); }
  void OnSample(const SampleRecord& record) override { samples_.push_back(record); }
  const std::vector<SampleRecord>& samples() const { return samples_; }

 private:
  std::vector<SampleRecord> samples_;
};

// The fixture's scenario: scenarios/harsh.json with `paper-saturated` gains, shortened to the
// record. Loaded through the project's loader, so the rings follow the shipped files.
bench::HarshRequest RecordRequest() {
  bench::HarshRequest request;
  request.gains = "paper-saturated";
  request.duration_s = kRecordDuration_s;
  return request;
}

class Fixture {
 public:
  Fixture() {
    try {
      setup_ = bench::LoadHarsh(RecordRequest());
    } catch (const std::exception& e) {
      // Every benchmark that needs the fixture skips with this message.
      const std::string error = std::string("cannot load scenarios/harsh.json: ") + e.what();
      for (ControllerRing& r : rings_) r.error = error;
      return;
    }
    // The controller's gains as the closed loop holds them (nominal model and T_s from the
    // scenario); they do not depend on the law.
    const ClosedLoopProblem problem = setup_.Problem(ControlLaw::kPassive);
    gains_ = problem.gains;
    reference_ = problem.reference;
    for (std::size_t i = 0; i < kLaws.size(); ++i) rings_[i] = Record(kLaws[i]);
    // The model-level kernels run on the states of the proposed law (the paper's own).
    const ControllerRing& base = ring(ControlLaw::kProposedAsmc);
    if (!base.error.empty()) return;
    models_.resize(kRingSize);
    decoupled_.resize(kRingSize);
    for (std::size_t i = 0; i < kRingSize; ++i) {
      const Measurement& m = base.entries[i].measurement;
      ComputeCraneModel(gains_.nominal, m.q, m.qd, m.ship, &models_[i]);
      decoupled_[i] = Decouple(models_[i]);
    }
  }

  const ControllerRing& ring(ControlLaw law) const {
    return rings_[static_cast<std::size_t>(law.index())];
  }
  const Plant& plant() const { return *setup_.plant; }
  const ControllerGains& gains() const { return gains_; }
  const ReferenceSettings& reference() const { return reference_; }
  const std::vector<CraneModel>& models() const { return models_; }
  const std::vector<DecoupledModel>& decoupled() const { return decoupled_; }

 private:
  ControllerRing Record(ControlLaw law) const {
    ControllerRing ring;
    const std::string name(ControlLawName(law));
    const ClosedLoopProblem problem = setup_.Problem(law);
    const std::size_t expected =
        static_cast<std::size_t>(std::lround(kRecordDuration_s / gains_.sample_period_s)) + 1;
    StoreSamples sink(expected);
    const RunOutcome outcome = RunClosedLoop(problem, &sink);
    const std::vector<SampleRecord>& rec = sink.samples();
    if (outcome.status != RunStatus::kOk || rec.size() != expected) {
      ring.error = name + ": recording run failed: " + outcome.reason;
      return ring;
    }
    // Replay the law over the whole record to recover the memory before each step; the replay
    // must reproduce the closed loop exactly.
    std::vector<ControllerMemory> memory_before(rec.size());
    ControllerMemory memory = InitialMemory(gains_);
    for (std::size_t k = 0; k < rec.size(); ++k) {
      const SampleRecord& r = rec[k];
      memory_before[k] = memory;
      const Measurement m{r.t, r.q, r.qd, r.ship};
      const ReferenceSample ref =
          EvaluateReference(reference_, gains_.nominal.crane_height_m, r.t, r.ship);
      const ControlOutput out = ControllerStep(law, gains_, &memory, m, r.reference);
      if (!(out.u_cmd == r.control.u_cmd) || !(ref.position == r.reference.position) ||
          !(ref.acceleration == r.reference.acceleration)) {
        ring.error =
            name + ": replay differs from the recorded closed loop at t = " + std::to_string(r.t) +
            " s";
        return ring;
      }
    }
    ring.entries.resize(kRingSize);
    for (std::size_t i = 0; i < kRingSize; ++i) {
      const std::size_t k = i * rec.size() / kRingSize;
      const SampleRecord& r = rec[k];
      RingEntry& e = ring.entries[i];
      e.measurement = Measurement{r.t, r.q, r.qd, r.ship};
      e.reference = r.reference;
      e.memory = memory_before[k];
      e.state << r.q, r.qd;
      e.u_applied = r.u_applied;
    }
    return ring;
  }

  bench::HarshSetup setup_;
  ControllerGains gains_;
  ReferenceSettings reference_;  // harsh.json's circle (35)
  std::array<ControllerRing, kLaws.size()> rings_;
  std::vector<CraneModel> models_;  // nominal model at each state of the proposed-asmc ring
  std::vector<DecoupledModel> decoupled_;
};

// Built on first use (outside any timed region), once per process.
const Fixture& GetFixture() {
  static const Fixture fixture;
  return fixture;
}

// The ring of `law`, or nullptr after marking the benchmark skipped.
const ControllerRing* RingOrSkip(benchmark::State& state, ControlLaw law) {
  const ControllerRing& ring = GetFixture().ring(law);
  if (!ring.error.empty()) {
    state.SkipWithError(ring.error.c_str());
    return nullptr;
  }
  return &ring;
}

// items/s and time_per_step for `steps` steps in the whole timed loop. time_per_step is seconds per
// step (kIsRate divides by the elapsed CPU time, kInvert inverts): the console prints it with an SI
// prefix, e.g. "325ns"; the JSON output holds seconds.
void ReportPerStep(benchmark::State& state, double steps) {
  state.SetItemsProcessed(static_cast<int64_t>(steps));
  state.counters["time_per_step"] =
      benchmark::Counter(steps, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

// Kernels: one step per iteration.
void ReportKernel(benchmark::State& state, long operator_new_calls) {
  const double steps = static_cast<double>(state.iterations());
  ReportPerStep(state, steps);
  state.counters["allocs_per_step"] =
      benchmark::Counter(static_cast<double>(operator_new_calls) / steps);
}

// The pure control-law step: reference precomputed (recorded) in the ring.
void BM_ControllerStep(benchmark::State& state, ControlLaw law) {
  const ControllerRing* ring = RingOrSkip(state, law);
  if (ring == nullptr) return;
  const ControllerGains& gains = GetFixture().gains();
  const long new_calls = OperatorNewCalls();
  std::size_t i = 0;
  for (auto _ : state) {
    const RingEntry& e = ring->entries[i];
    ControllerMemory memory = e.memory;
    const ControlOutput out = ControllerStep(law, gains, &memory, e.measurement, e.reference);
    benchmark::DoNotOptimize(out);
    benchmark::DoNotOptimize(memory);
    i = (i + 1) & (kRingSize - 1);
  }
  ReportKernel(state, OperatorNewCalls() - new_calls);
}

// The whole per-sample controller work of the closed loop: reference (35) for the measured ship
// attitude, the law, the actuator limit.
void BM_ControllerSample(benchmark::State& state, ControlLaw law) {
  const ControllerRing* ring = RingOrSkip(state, law);
  if (ring == nullptr) return;
  const Fixture& f = GetFixture();
  const ControllerGains& gains = f.gains();
  const long new_calls = OperatorNewCalls();
  std::size_t i = 0;
  for (auto _ : state) {
    const RingEntry& e = ring->entries[i];
    ControllerMemory memory = e.memory;
    const ReferenceSample ref = EvaluateReference(f.reference(), gains.nominal.crane_height_m,
                                                  e.measurement.t, e.measurement.ship);
    const ControlOutput out = ControllerStep(law, gains, &memory, e.measurement, ref);
    const Vec2 u = SaturateForce(out.u_cmd, gains.force_limit_N);
    benchmark::DoNotOptimize(u);
    benchmark::DoNotOptimize(out);
    benchmark::DoNotOptimize(memory);
    i = (i + 1) & (kRingSize - 1);
  }
  ReportKernel(state, OperatorNewCalls() - new_calls);
}

// M(q,t), n(q,q̇,t), J_l and the kinematics with the controller's nominal parameters.
void BM_ModelMatrices(benchmark::State& state) {
  const ControllerRing* ring = RingOrSkip(state, ControlLaw::kProposedAsmc);
  if (ring == nullptr) return;
  const CraneParameters& nominal = GetFixture().gains().nominal;
  const long new_calls = OperatorNewCalls();
  std::size_t i = 0;
  CraneModel model;
  for (auto _ : state) {
    const Measurement& m = ring->entries[i].measurement;
    ComputeCraneModel(nominal, m.q, m.qd, m.ship, &model);
    benchmark::DoNotOptimize(model);
    benchmark::ClobberMemory();
    i = (i + 1) & (kRingSize - 1);
  }
  ReportKernel(state, OperatorNewCalls() - new_calls);
}

// η = −M⁻¹n and the blocks b_a, b_u of M⁻¹ (5)–(10), from precomputed models.
void BM_Decouple(benchmark::State& state) {
  if (RingOrSkip(state, ControlLaw::kProposedAsmc) == nullptr) return;
  const std::vector<CraneModel>& models = GetFixture().models();
  const long new_calls = OperatorNewCalls();
  std::size_t i = 0;
  for (auto _ : state) {
    const DecoupledModel d = Decouple(models[i]);
    benchmark::DoNotOptimize(d);
    i = (i + 1) & (kRingSize - 1);
  }
  ReportKernel(state, OperatorNewCalls() - new_calls);
}

// σ (13), Ψ and Γ (16) from precomputed decoupled models.
void BM_SlidingTerms(benchmark::State& state) {
  const ControllerRing* ring = RingOrSkip(state, ControlLaw::kProposedAsmc);
  if (ring == nullptr) return;
  const Fixture& f = GetFixture();
  const std::vector<DecoupledModel>& decoupled = f.decoupled();
  const long new_calls = OperatorNewCalls();
  std::size_t i = 0;
  for (auto _ : state) {
    const RingEntry& e = ring->entries[i];
    const SlidingTerms terms =
        ComputeSlidingTerms(decoupled[i], f.gains().surface, e.measurement, e.reference,
                            f.gains().include_reference_acceleration);
    benchmark::DoNotOptimize(terms);
    i = (i + 1) & (kRingSize - 1);
  }
  ReportKernel(state, OperatorNewCalls() - new_calls);
}

// ẏ = f(t, y, u) of the plant with the true parameters, ship motion and disturbances.
void BM_PlantRhs(benchmark::State& state) {
  const ControllerRing* ring = RingOrSkip(state, ControlLaw::kProposedAsmc);
  if (ring == nullptr) return;
  const Plant& plant = GetFixture().plant();
  const long new_calls = OperatorNewCalls();
  std::size_t i = 0;
  for (auto _ : state) {
    const RingEntry& e = ring->entries[i];
    const Vec8 dy = plant.Derivative(e.measurement.t, e.state, e.u_applied);
    benchmark::DoNotOptimize(dy);
    i = (i + 1) & (kRingSize - 1);
  }
  ReportKernel(state, OperatorNewCalls() - new_calls);
}

// φ, ψ, z with two derivatives each: the Sea State 3 harmonics at the ring's sample times.
void BM_ShipSample(benchmark::State& state) {
  const ControllerRing* ring = RingOrSkip(state, ControlLaw::kProposedAsmc);
  if (ring == nullptr) return;
  const ShipMotion& ship = GetFixture().plant().ship();
  const long new_calls = OperatorNewCalls();
  std::size_t i = 0;
  for (auto _ : state) {
    const ShipState s = ship.Sample(ring->entries[i].measurement.t);
    benchmark::DoNotOptimize(s);
    i = (i + 1) & (kRingSize - 1);
  }
  ReportKernel(state, OperatorNewCalls() - new_calls);
}

// Whole closed-loop runs, loaded from harsh.json (outside the timed loop) with `request`'s gains,
// duration and integrator. No sink: what is timed is the simulation itself (integrator set-up,
// plant observation, controller, integration), not a recorder.
struct WholeRunTotals {
  long samples = 0;
  long steps = 0;
  long rhs_evaluations = 0;
  long operator_new_calls = 0;
  bool ok = false;  // false: the benchmark was skipped with an error
};

WholeRunTotals TimeWholeRuns(benchmark::State& state, const bench::HarshRequest& request,
                             ControlLaw law) {
  WholeRunTotals totals;
  ClosedLoopProblem problem;
  std::optional<bench::HarshSetup> setup;
  try {
    bench::HarshAttempt attempt = bench::TryLoadHarsh(request);
    if (!attempt.setup) {
      state.SkipWithError(("unavailable: " + attempt.unavailable).c_str());
      return totals;
    }
    setup = std::move(attempt.setup);
    problem = setup->Problem(law);
  } catch (const std::exception& e) {
    state.SkipWithError((std::string("set-up failed: ") + e.what()).c_str());
    return totals;
  }
  const long new_calls = OperatorNewCalls();
  for (auto _ : state) {
    const RunOutcome outcome = RunClosedLoop(problem, nullptr);
    if (outcome.status != RunStatus::kOk) {
      state.SkipWithError(("closed loop failed: " + outcome.reason).c_str());
      return totals;
    }
    totals.samples += outcome.samples;
    totals.steps += outcome.solver.steps;
    totals.rhs_evaluations += outcome.solver.rhs_evaluations;
    benchmark::DoNotOptimize(outcome);
  }
  totals.operator_new_calls = OperatorNewCalls() - new_calls;  // before the counters allocate
  totals.ok = true;
  return totals;
}

// Set-up allocations of a run (delay line, integrator); none per sample.
void ReportAllocsPerRun(benchmark::State& state, const WholeRunTotals& totals) {
  state.counters["allocs_per_run"] = benchmark::Counter(
      static_cast<double>(totals.operator_new_calls), benchmark::Counter::kAvgIterations);
}

// One simulated second (samples t = 0 … 1 s, the saturated transient) of the closed loop from the
// harsh initial state, with the scenario's integrator (`adams`) or `integrator`.
void BM_ClosedLoopSecond(benchmark::State& state, ControlLaw law, nlohmann::json integrator) {
  bench::HarshRequest request = RecordRequest();
  request.duration_s = 1.0;
  request.integrator = std::move(integrator);
  const WholeRunTotals totals = TimeWholeRuns(state, request, law);
  if (!totals.ok) return;
  const double n = static_cast<double>(totals.samples);
  ReportPerStep(state, n);
  ReportAllocsPerRun(state, totals);
  state.counters["rhs_per_step"] =
      benchmark::Counter(static_cast<double>(totals.rhs_evaluations) / n);
}

// A whole 100 s harsh run (the docs/design.md#performance-goals "100 s scenario" target): CPU time
// per run, and the integrator's work per sample period (counts / (samples − 1)).
void BM_Run100s(benchmark::State& state, ControlLaw law, bench::HarshRequest request) {
  const WholeRunTotals totals = TimeWholeRuns(state, request, law);
  if (!totals.ok) return;
  ReportAllocsPerRun(state, totals);
  // Every iteration is one identical run (deterministic), so the totals divide by the totals.
  state.counters["steps_per_sample"] =
      benchmark::Counter(bench::PerSamplePeriod(totals.steps, totals.samples));
  state.counters["rhs_per_sample"] =
      benchmark::Counter(bench::PerSamplePeriod(totals.rhs_evaluations, totals.samples));
}

// The methods of BM_Run100s: the scenario's own integrator (the CVODE default of the accuracy bar:
// Adams, rtol 1e-9, atol 1e-11, no ReInit), RK4 with one step per sample, the fast path (erk,
// Dormand–Prince 5(4), rtol 1e-6), the Bogacki–Shampine pair it replaced and ARKODE's ERKStep with
// that pair.
struct WholeRunMethod {
  const char* name;
  nlohmann::json integrator;  // null: the scenario's own
};

std::vector<WholeRunMethod> WholeRunMethods() {
  return {{"adams", nullptr},
          {"rk4x1", bench::Rk4Integrator(1)},
          {"erk-dp54", bench::ExplicitRkIntegrator("erk", bench::kDormandPrince54, 1e-6)},
          {"erk-bs32", bench::ExplicitRkIntegrator("erk", bench::kBogackiShampine32, 1e-6)},
          {"arkode-erk-bs32",
           bench::ExplicitRkIntegrator("arkode-erk", bench::kBogackiShampine32, 1e-6)}};
}

[[maybe_unused]] const bool kRegistered = [] {
  for (ControlLaw law : kLaws) {
    const std::string name(ControlLawName(law));
    benchmark::RegisterBenchmark(("BM_ControllerStep/" + name).c_str(), BM_ControllerStep, law)
        ->Unit(benchmark::kNanosecond);
  }
  for (ControlLaw law : kLaws) {
    const std::string name(ControlLawName(law));
    benchmark::RegisterBenchmark(("BM_ControllerSample/" + name).c_str(), BM_ControllerSample, law)
        ->Unit(benchmark::kNanosecond);
  }
  benchmark::RegisterBenchmark("BM_ModelMatrices", BM_ModelMatrices)->Unit(benchmark::kNanosecond);
  benchmark::RegisterBenchmark("BM_Decouple", BM_Decouple)->Unit(benchmark::kNanosecond);
  benchmark::RegisterBenchmark("BM_SlidingTerms", BM_SlidingTerms)->Unit(benchmark::kNanosecond);
  benchmark::RegisterBenchmark("BM_PlantRhs", BM_PlantRhs)->Unit(benchmark::kNanosecond);
  benchmark::RegisterBenchmark("BM_ShipSample", BM_ShipSample)->Unit(benchmark::kNanosecond);
  for (const WholeRunMethod& method :
       std::vector<WholeRunMethod>{{"adams", nullptr}, {"rk4x1", bench::Rk4Integrator(1)}}) {
    for (ControlLaw law : kLaws) {
      const std::string name =
          "BM_ClosedLoopSecond/" + std::string(ControlLawName(law)) + "/" + method.name;
      benchmark::RegisterBenchmark(name.c_str(), BM_ClosedLoopSecond, law, method.integrator)
          ->Unit(benchmark::kMillisecond);
    }
  }
  // One iteration per repetition: a run takes 0.2–3 s of CPU, and every run is the same
  // deterministic computation; --benchmark_repetitions gives the spread.
  for (const char* gains : {"paper-saturated", "retuned"}) {
    for (ControlLaw law : kLaws) {
      if (law == ControlLaw::kPassive) continue;  // the three sliding-mode laws
      for (const WholeRunMethod& method : WholeRunMethods()) {
        bench::HarshRequest request;
        request.gains = gains;
        request.duration_s = 100.0;
        request.integrator = method.integrator;
        const std::string name =
            "BM_Run100s/" + std::string(ControlLawName(law)) + "/" + gains + "/" + method.name;
        benchmark::RegisterBenchmark(name.c_str(), BM_Run100s, law, request)
            ->Unit(benchmark::kMillisecond)
            ->Iterations(1);
      }
    }
  }
  return true;
}();

}  // namespace
}  // namespace cranebench
