// The solver work of the default configurations, gated (issue "Fast runs"): RHS evaluations and
// steps per sample are deterministic, so a change that makes the integrator do much more work
// fails here, while wall times stay in the benchmarks (bench/README.md).
//
// Short versions (5 s, the transient of the large initial swing included) of the shipped paper
// scenarios, each law of their controller list, on
//   - the scenarios' own integrator (the CVODE default: Adams, rtol 1e-9, CVODE's own order), and
//   - the sweeps' default, the fast path (erk, Dormand–Prince 5(4), rtol 1e-6).
// Each ceiling is about 1.3× the worst value measured when it was set (in the comment), so noise
// from a harmless change passes and a doubling of the work does not.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "harness/batch/sweep.hpp"
#include "scenarios/reader/scenario.hpp"

namespace cranebench {
namespace {

struct Work {
  double rhs_per_sample = 0.0;
  double steps_per_sample = 0.0;
  double models_per_sample = 0.0;
};

Work RunShort(const std::string& scenario, ControlLaw law, const std::vector<std::string>& sets) {
  std::vector<std::string> overrides = sets;
  overrides.push_back("/simulation/duration_s=5");
  const Scenario sc = LoadScenario(ShippedDataDir() / (scenario + ".json"), overrides);
  const GainSet gains = LoadGainSet(sc);
  const Plant plant(sc.plant, sc.ship, sc.disturbances);
  const RunOutcome o = RunClosedLoop(MakeProblem(sc, plant, law, gains), nullptr);
  EXPECT_EQ(o.status, RunStatus::kOk) << scenario << " " << ControlLawName(law) << ": " << o.reason;
  const double n = static_cast<double>(o.samples);
  return {static_cast<double>(o.solver.rhs_evaluations) / n,
          static_cast<double>(o.solver.steps) / n,
          static_cast<double>(o.solver.model_evaluations) / n};
}

const std::vector<std::string> kPaperSet = {"c1-waves", "c2-uncertainty", "c3-initial-swing",
                                            "c4-impact", "harsh"};
const std::vector<ControlLaw> kLaws = {ControlLaw::kProposedAsmc, ControlLaw::kZhuKhayatiAsmc,
                                       ControlLaw::kNgoHongSmc};

TEST(SolverCost, CvodeDefaultStaysUnderItsCeilings) {
  // Measured when set (RHS / steps per sample, worst over the five scenarios), for the default
  // chosen by the accuracy bar (rtol 1e-9; it replaced rtol 1e-6 with an order cap of 2, at
  // 14.1 / 5.75 and 8.4 / 3.9): the two ASMCs 24.5 / 9.31 (c1-waves, Zhu–Khayati: every sample's
  // bang-bang jump costs error-test failures), the SMC 22.1 / 8.93 (harsh).
  for (const std::string& scenario : kPaperSet) {
    for (ControlLaw law : kLaws) {
      const Work w = RunShort(scenario, law, {});
      std::printf("%-17s %-17s CVODE: %.2f RHS, %.2f steps per sample\n", scenario.c_str(),
                  std::string(ControlLawName(law)).c_str(), w.rhs_per_sample, w.steps_per_sample);
      const bool smc = law == ControlLaw::kNgoHongSmc;
      EXPECT_LE(w.rhs_per_sample, smc ? 29.0 : 32.0) << scenario << " " << ControlLawName(law);
      EXPECT_LE(w.steps_per_sample, smc ? 11.6 : 12.1) << scenario << " " << ControlLawName(law);
    }
  }
}

TEST(SolverCost, FastPathTakesOneStepPerSample) {
  // The fast path's promise: one Dormand–Prince step per sample (7 RHS, 6 model evaluations:
  // FSAL), sub-steps only where the error estimate asks. Measured when set, worst over the first
  // 5 s: 1.000 steps, 7.00 RHS, 6.00 models per sample (every scenario and law; the
  // Bogacki–Shampine pair it replaced took 1.093 steps, 4.48 RHS, 3.36 models).
  const std::string integrator = "/simulation/integrator=" + SweepDefaultIntegrator().dump();
  for (const std::string& scenario : kPaperSet) {
    for (ControlLaw law : kLaws) {
      const Work w = RunShort(scenario, law, {integrator});
      std::printf("%-17s %-17s erk: %.3f RHS, %.3f steps, %.3f models per sample\n",
                  scenario.c_str(), std::string(ControlLawName(law)).c_str(), w.rhs_per_sample,
                  w.steps_per_sample, w.models_per_sample);
      EXPECT_LE(w.steps_per_sample, 1.3) << scenario << " " << ControlLawName(law);
      EXPECT_LE(w.rhs_per_sample, 9.1) << scenario << " " << ControlLawName(law);
      EXPECT_LE(w.models_per_sample, 7.8) << scenario << " " << ControlLawName(law);
    }
  }
}

}  // namespace
}  // namespace cranebench
