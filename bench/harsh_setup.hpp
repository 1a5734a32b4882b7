// Shared by cranebench_bench and cranebench_integrator_study: the harsh scenario and the shipped
// gain sets loaded through the project's own loader (LoadScenario, LoadGainSet, MakeProblem), so
// the benchmarks and the study run exactly what scenarios/harsh.json and scenarios/gains/ say and
// cannot drift from them; and the integrator candidates, written as JSON objects for
// /simulation/integrator, so a method that the loader learns later (erk, arkode-erk,
// initial_step_s) works as soon as it is merged, and one that today's loader refuses is reported,
// not crashed on.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "scenarios/reader/scenario.hpp"
#include "sim/closed_loop.hpp"

namespace cranebench::bench {

// One loaded configuration. The plant is built from the scenario (Plant copies what it needs).
struct HarshSetup {
  Scenario scenario;
  GainSet gains;
  std::unique_ptr<Plant> plant;

  ClosedLoopProblem Problem(ControlLaw law) const;
};

struct HarshRequest {
  std::string scenario = "harsh";         // a shipped scenario name (the study's --scenario)
  std::string gains = "paper-saturated";  // a shipped gain-set name (scenarios/gains/)
  std::optional<double> duration_s;       // nullopt: the scenario's own (harsh: 100 s)
  // The whole /simulation/integrator object (a `--set` replaces it, so nothing of the scenario's
  // integrator is inherited); null: the scenario's own settings.
  nlohmann::json integrator;
};

// scenarios/<scenario>.json from ShippedDataDir(). Throws InputError when the loader refuses it.
HarshSetup LoadHarsh(const HarshRequest& request);

// LoadHarsh, or the loader's reason: an integrator that today's loader does not know (a method or
// key from a branch not merged yet) is "unavailable", not an error of the caller.
struct HarshAttempt {
  std::optional<HarshSetup> setup;
  std::string unavailable;  // the InputError's message when setup is empty
};
HarshAttempt TryLoadHarsh(const HarshRequest& request);

// Integrator objects for /simulation/integrator. atol = rtol · 1e-2 throughout, as the scenarios.
nlohmann::json AdamsIntegrator(double rtol, int max_order);  // max_order 0: CVODE's own
// CVODE Adams with CVodeReInit at every input change; initial_step_s > 0 sets CVodeSetInitStep
// (after every ReInit), max_order > 0 caps the order. Zero values are left out of the object, so
// such a candidate loads on a tree that does not know the key.
nlohmann::json AdamsReinitIntegrator(double rtol, double initial_step_s, int max_order);
nlohmann::json BdfIntegrator(double rtol);
// method "erk" (the project's embedded pair) or "arkode-erk" (ARKODE ERKStep); tableau
// "bogacki-shampine-3-2" or "dormand-prince-5-4".
nlohmann::json ExplicitRkIntegrator(const std::string& method, const std::string& tableau,
                                    double rtol);
nlohmann::json Rk4Integrator(int substeps);

inline constexpr const char* kBogackiShampine32 = "bogacki-shampine-3-2";
inline constexpr const char* kDormandPrince54 = "dormand-prince-5-4";

// The per-run statistics of RunOutcome::solver divided by the sample periods integrated
// (samples − 1: a 100 s run at 1 kHz has 100 001 samples and 100 000 intervals), so RK4 with one
// sub-step is exactly 4 RHS evaluations per sample.
double PerSamplePeriod(long count, long samples);

// CPU time of the calling thread (CLOCK_THREAD_CPUTIME_ID) in seconds: what one run costs, without
// the other engineers' processes that share the machine. Throws std::runtime_error if the clock
// cannot be read.
double ThreadCpuSeconds();

}  // namespace cranebench::bench
