// The behaviour the paper's printed gains really show (docs/design.md#controllers), on the shipped
// `harsh` scenario with the shipped gain sets. These are facts of the gains, not bugs to tune away.
#include <gtest/gtest.h>

#include <cmath>

#include "scenarios/reader/scenario.hpp"
#include "sim/run_recorder.hpp"

namespace cranebench {
namespace {

struct MaxSwing : SampleSink {
  double max_swing = 0.0, max_force = 0.0;
  void OnSample(const SampleRecord& r) override {
    max_swing = std::max(max_swing, std::hypot(r.q[kDelta], r.q[kTheta]));
    max_force = std::max(max_force, r.u_applied.cwiseAbs().maxCoeff());
  }
};

RunOutcome RunLaw(const Scenario& sc, const GainSet& gains, ControlLaw law, MaxSwing* sink) {
  const Plant plant(sc.plant, sc.ship, sc.disturbances);
  return RunClosedLoop(MakeProblem(sc, plant, law, gains), sink);
}

TEST(PaperGains, LiteralGainsBlowUpBothAsmcsAndTheSmcRuns) {
  const Scenario sc = LoadScenario(ShippedDataDir() / "harsh.json");
  const GainSet paper = LoadGainSet("paper");
  for (ControlLaw law : {ControlLaw::kProposedAsmc, ControlLaw::kZhuKhayatiAsmc}) {
    MaxSwing sink;
    const RunOutcome o = RunLaw(sc, paper, law, &sink);
    EXPECT_EQ(o.status, RunStatus::kFailed) << ControlLawName(law);
    EXPECT_LE(o.failure_time_s, 0.005);  // within the first samples
    EXPECT_NE(o.reason.find("control force non-finite or above 1e+09 N"), std::string::npos)
        << o.reason;
  }
  MaxSwing sink;
  const RunOutcome smc = RunLaw(sc, paper, ControlLaw::kNgoHongSmc, &sink);
  EXPECT_EQ(smc.status, RunStatus::kOk) << smc.reason;
  EXPECT_LT(sink.max_swing, 1.45);
}

TEST(PaperGains, SaturatedGainsStayBoundedFor100sOnTheHarshConditions) {
  const Scenario sc = LoadScenario(ShippedDataDir() / "harsh.json");
  ASSERT_EQ(sc.simulation.duration_s, 100.0);
  const GainSet sat = LoadGainSet("paper-saturated");
  EXPECT_EQ(sat.gains.force_limit_N, 50.0);
  EXPECT_EQ(sat.gains.k_star_min_N, 0.0);
  for (ControlLaw law :
       {ControlLaw::kProposedAsmc, ControlLaw::kZhuKhayatiAsmc, ControlLaw::kNgoHongSmc}) {
    MaxSwing sink;
    const RunOutcome o = RunLaw(sc, sat, law, &sink);
    EXPECT_EQ(o.status, RunStatus::kOk) << ControlLawName(law) << ": " << o.reason;
    EXPECT_EQ(o.samples, 100001);
    EXPECT_LT(sink.max_swing, 1.45) << ControlLawName(law);
    EXPECT_LE(sink.max_force, 50.0) << ControlLawName(law);
  }
}

TEST(PaperGains, SaturatedSwingDecaysSlowly) {
  // docs/design.md#controllers: on σ = 0 the swing is nearly undamped for (37); with the force
  // limit the swing decays with a time constant of ~30–50 s. Checked on the proposed law over the
  // first window.
  const Scenario sc = LoadScenario(ShippedDataDir() / "c3-initial-swing.json");
  const GainSet sat = LoadGainSet("paper-saturated");
  const Plant plant(sc.plant, sc.ship, sc.disturbances);
  RunRecorder rec(0, 100001, true);
  const RunOutcome o = RunClosedLoop(MakeProblem(sc, plant, ControlLaw::kProposedAsmc, sat), &rec);
  ASSERT_EQ(o.status, RunStatus::kOk) << o.reason;
  const RunMetrics m = rec.ComputeMetrics(sc.window_starts_s, sc.simulation.duration_s);
  ASSERT_TRUE(m.windows[0].decay_time_constant_s.has_value());
  std::printf("c3 proposed-asmc, paper-saturated: decay time constant %.1f s\n",
              *m.windows[0].decay_time_constant_s);
  EXPECT_GT(*m.windows[0].decay_time_constant_s, 15.0);
  EXPECT_FALSE(m.windows[0].t_red_swing_s[0].has_value())
      << "the paper's 6 s reduction below 0.02 rad is not reproducible with its gains";
}

}  // namespace
}  // namespace cranebench
