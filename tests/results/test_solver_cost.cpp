// The solver work of the default configurations, gated (issue "Fast runs"): RHS evaluations and
// steps per sample are deterministic, so a change that makes the integrator do much more work
// fails here, while wall times stay in the benchmarks (bench/README.md).
//
// Short versions (5 s, the transient of the large initial swing included) of the shipped paper
// scenarios, each law of their controller list, on
//   - the scenarios' own integrator (the CVODE default: Adams, rtol 1e-6, max_order 2), and
//   - the sweeps' default, the fast path (erk, Bogacki–Shampine 3(2), rtol 1e-6).
// Each ceiling is about 1.3× the worst value measured when it was set (in the comment), so noise
// from a harmless change passes and a doubling of the work does not.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "results/batch/sweep.hpp"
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
  // Measured when set (RHS / steps per sample, worst over the five scenarios): the two ASMCs
  // 14.1 / 5.75 (c1-waves, Zhu–Khayati: every sample's bang-bang jump costs error-test failures),
  // the SMC 8.4 / 3.9 (c2-uncertainty; 1.6 / 1.2 on c1-waves).
  for (const std::string& scenario : kPaperSet) {
    for (ControlLaw law : kLaws) {
      const Work w = RunShort(scenario, law, {});
      std::printf("%-17s %-17s CVODE: %.2f RHS, %.2f steps per sample\n", scenario.c_str(),
                  std::string(ControlLawName(law)).c_str(), w.rhs_per_sample, w.steps_per_sample);
      const bool smc = law == ControlLaw::kNgoHongSmc;
      EXPECT_LE(w.rhs_per_sample, smc ? 11.0 : 18.0) << scenario << " " << ControlLawName(law);
      EXPECT_LE(w.steps_per_sample, smc ? 5.2 : 7.5) << scenario << " " << ControlLawName(law);
    }
  }
}

TEST(SolverCost, FastPathTakesOneStepPerSample) {
  // The fast path's promise: one Bogacki–Shampine step per sample (4 RHS, 3 model evaluations),
  // sub-steps only where the error estimate asks. Measured when set, worst over the first 5 s
  // (the transient; 100 s runs average 1.002): 1.093 steps, 4.48 RHS, 3.36 models per sample
  // (c2-uncertainty, the ASMCs).
  const std::string integrator = "/simulation/integrator=" + SweepDefaultIntegrator().dump();
  for (const std::string& scenario : kPaperSet) {
    for (ControlLaw law : kLaws) {
      const Work w = RunShort(scenario, law, {integrator});
      std::printf("%-17s %-17s erk: %.3f RHS, %.3f steps, %.3f models per sample\n",
                  scenario.c_str(), std::string(ControlLawName(law)).c_str(), w.rhs_per_sample,
                  w.steps_per_sample, w.models_per_sample);
      EXPECT_LE(w.steps_per_sample, 1.4) << scenario << " " << ControlLawName(law);
      EXPECT_LE(w.rhs_per_sample, 5.6) << scenario << " " << ControlLawName(law);
      EXPECT_LE(w.models_per_sample, 4.2) << scenario << " " << ControlLawName(law);
    }
  }
}

}  // namespace
}  // namespace cranebench
