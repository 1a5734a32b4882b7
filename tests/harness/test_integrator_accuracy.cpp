// The accuracy bar (README "Accuracy bar"), checked in CI for every integrator setting that is a
// default anywhere — the shipped scenarios' own (what `run` uses), the struct default of
// IntegratorSettings (a scenario without an integrator section), the integrator of a sweep and of
// a tune whose file names none (the fast path) — against a tight reference of the same run, over
// the full duration of every shipped scenario (harsh also with the `retuned` gains; rig-harsh for
// the passive crane, its controlled runs only compared and reported: see Case::held_to_bar):
//
//   law               bar against the reference
//   passive           max |Δδ|, |Δθ| ≤ 1e-6 rad and max |Δx|, |Δy| ≤ 1e-6 m
//   ngo-hong-smc      max |Δδ|, |Δθ| ≤ 1e-5 rad and max |Δx|, |Δy| ≤ 1e-5 m
//   zhu-khayati-asmc  every swing metric within 0.1 % (null in one run only: a failure)
//   proposed-asmc     every swing metric within 0.5 %
//
// The switching laws are held to their metrics, not their trajectories: where ‖σ‖ → 0 the unit
// vector σ/‖σ‖ of their switching term turns a difference at rounding level into a different
// force, so two accurate integrators (here the reference and CVODE at rtol 1e-12) differ by
// 3.7e-4 rad on the swing of the Zhu–Khayati ASMC (docs/performance.md has the measurement).
//
// The reference is the project's Dormand–Prince 5(4) pair at rtol 1e-12, atol 1e-14: a one-step
// method restarts at every jump of the zero-order-held force with no history to lose. Its own
// error is checked here too, for the passive crane and the SMC (whose trajectories are well
// conditioned): the same pair with at most a quarter sample per step is 4⁵ = 1024 times more
// accurate, so their difference is the reference's error. The test computes errors and counts;
// it times nothing.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "harness/batch/sweep.hpp"
#include "scenarios/reader/integrator_presets.hpp"
#include "scenarios/reader/scenario.hpp"
#include "scenarios/reader/shipped_data.hpp"
#include "scenarios/reader/tune_file.hpp"
#include "sim/run_comparison.hpp"

namespace cranebench {
namespace {

namespace fs = std::filesystem;

constexpr double kPassiveBar = 1e-6;           // rad and m
constexpr double kSmcBar = 1e-5;               // rad and m
constexpr double kZhuKhayatiMetricBar = 1e-3;  // relative
constexpr double kProposedMetricBar = 5e-3;    // relative
// The reference's own error may be at most a tenth of the tightest bar. Measured: 4.4e-10 rad
// at most for the SMC; 1.2e-8 rad for the passive crane over 100 s of harsh, where the undamped
// swing on the moving ship amplifies any rounding-level difference about 1000-fold between 10 s
// (1e-11) and 100 s, so that no two discretisations agree better there.
constexpr double kReferenceSelfBar = 1e-7;

// The reference (`--integrator reference`); max_step_s > 0 bounds its steps, 0 leaves them to its
// error estimate (one per sample where it passes).
nlohmann::json ReferenceIntegrator(double max_step_s) {
  nlohmann::json j = IntegratorPreset("reference");
  if (max_step_s > 0.0) j["max_step_s"] = max_step_s;
  return j;
}

std::vector<std::string> WithIntegrator(const std::optional<nlohmann::json>& value) {
  if (!value) return {};
  return {std::string(kIntegratorPointer) + "=" + value->dump()};
}

// One default integrator and the places that use it.
struct DefaultIntegrator {
  // The value of --set /simulation/integrator=: none, the scenario's own; null, the struct default
  std::optional<nlohmann::json> set_value;
  IntegratorSettings settings;
  std::string users;
};

// The distinct integrator settings a user gets without asking for one, for `scenario`.
std::vector<DefaultIntegrator> DefaultIntegrators(const std::string& scenario) {
  const fs::path file = ShippedDataDir() / (scenario + ".json");
  std::vector<DefaultIntegrator> all;
  auto add = [&](const std::optional<nlohmann::json>& set_value, const std::string& user) {
    const IntegratorSettings s =
        LoadScenario(file, WithIntegrator(set_value)).simulation.integrator;
    for (DefaultIntegrator& d : all) {
      if (d.settings == s) {
        d.users += ", " + user;
        return;
      }
    }
    all.push_back({set_value, s, user});
  };
  // A sweep's or a tune's null integrator means each scenario's own.
  auto own_if_null = [](const nlohmann::json& j) {
    return j.is_null() ? std::nullopt : std::optional<nlohmann::json>(j);
  };
  add(std::nullopt, "run (the scenario's own)");
  add(nlohmann::json(nullptr), "the struct default");
  add(own_if_null(LoadSweep(ShippedDataDir() / "sweeps" / "lambda.json").integrator), "sweep");
  add(own_if_null(LoadTune(ShippedDataDir() / "tune" / "ngo-hong-smc.json").integrator), "tune");
  return all;
}

struct Case {
  std::string scenario;
  std::string gains;  // empty: the scenario's own
  ControlLaw law;
  // false: the run is compared and reported, and only the reference's own error is checked.
  // rig-harsh with a controller: its quantised encoders (1.5e-3 rad per count) and Coulomb
  // friction make the closed loop so sensitive that the reference and a default differ by
  // O(1e-3) rad (docs/performance.md, measured), while the reference and its quarter-step twin
  // agree to 1e-11: the difference is the loop's, not an integration error a default could meet.
  bool held_to_bar = true;
};

void PrintTo(const Case& c, std::ostream* os) {
  *os << c.scenario << "/" << (c.gains.empty() ? "own gains" : c.gains) << "/"
      << ControlLawName(c.law);
}

std::string CaseName(const testing::TestParamInfo<Case>& info) {
  std::string name = info.param.scenario + "_" +
                     (info.param.gains.empty() ? std::string("own") : info.param.gains) + "_" +
                     std::string(ControlLawName(info.param.law));
  for (char& c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return name;
}

std::vector<Case> Cases() {
  std::vector<Case> cases;
  const ControlLaw laws[] = {ControlLaw::kPassive, ControlLaw::kNgoHongSmc,
                             ControlLaw::kZhuKhayatiAsmc, ControlLaw::kProposedAsmc};
  for (const std::string& scenario : ShippedScenarioNames()) {
    const bool rig = scenario.rfind("rig-", 0) == 0;
    for (ControlLaw law : laws) {
      cases.push_back({scenario, "", law, !rig || law == ControlLaw::kPassive});
    }
  }
  for (ControlLaw law : laws) cases.push_back({"harsh", "retuned", law});
  return cases;
}

ComparedRun Record(const Case& c, const std::vector<std::string>& overrides) {
  const Scenario sc = LoadScenario(ShippedDataDir() / (c.scenario + ".json"), overrides);
  const GainSet gains = c.gains.empty() ? LoadGainSet(sc) : LoadGainSet(sc, c.gains);
  const Plant plant(sc.plant, sc.ship, sc.disturbances);
  return RecordComparedRun(MakeProblem(sc, plant, c.law, gains), sc.window_starts_s);
}

class IntegratorAccuracy : public testing::TestWithParam<Case> {};

TEST_P(IntegratorAccuracy, EveryDefaultMeetsTheBar) {
  const Case& c = GetParam();
  const std::string label = c.scenario + "/" + (c.gains.empty() ? "own gains" : c.gains) + "/" +
                            std::string(ControlLawName(c.law));
  const double sample_period_s =
      LoadScenario(ShippedDataDir() / (c.scenario + ".json")).sample_period_s;
  const ComparedRun reference = Record(c, WithIntegrator(ReferenceIntegrator(0.0)));
  ASSERT_EQ(reference.outcome.status, RunStatus::kOk) << label << ": " << reference.outcome.reason;
  const bool trajectory_bar = c.law == ControlLaw::kPassive || c.law == ControlLaw::kNgoHongSmc;
  if (trajectory_bar || !c.held_to_bar) {
    const ComparedRun finer =
        Record(c, WithIntegrator(ReferenceIntegrator(0.25 * sample_period_s)));
    ASSERT_EQ(finer.outcome.status, RunStatus::kOk) << label << ": " << finer.outcome.reason;
    const TrajectoryDifference d = CompareTrajectories(*reference.trajectory, *finer.trajectory);
    std::printf("%-40s reference error (vs steps of T_s/4): %.1e m, %.1e rad\n", label.c_str(),
                d.trolley_m(), d.angles_rad());
    EXPECT_LE(d.trolley_m(), kReferenceSelfBar) << label;
    EXPECT_LE(d.angles_rad(), kReferenceSelfBar) << label;
  }
  for (const DefaultIntegrator& integrator : DefaultIntegrators(c.scenario)) {
    const ComparedRun run = Record(c, WithIntegrator(integrator.set_value));
    const std::string what = label + " with " + integrator.users;
    ASSERT_EQ(run.outcome.status, RunStatus::kOk) << what << ": " << run.outcome.reason;
    ASSERT_EQ(run.outcome.samples, reference.outcome.samples) << what;
    const TrajectoryDifference d = CompareTrajectories(*run.trajectory, *reference.trajectory);
    const MetricComparison m = CompareMetrics(run.metrics, reference.metrics);
    std::printf(
        "%-40s %-11s rtol %.0e: max |dx| %.1e, |dy| %.1e m, |ddelta| %.1e, |dtheta| %.1e rad; "
        "swing metrics %.4f %% (%s); %.2f steps, %.2f RHS per sample [%s]\n",
        label.c_str(), IntegrationMethodName(integrator.settings.method),
        integrator.settings.relative_tolerance, d.max_abs[kX], d.max_abs[kY], d.max_abs[kDelta],
        d.max_abs[kTheta], 100.0 * m.max_swing(), m.worst_swing_metric.c_str(),
        static_cast<double>(run.outcome.solver.steps) / static_cast<double>(run.outcome.samples),
        static_cast<double>(run.outcome.solver.rhs_evaluations) /
            static_cast<double>(run.outcome.samples),
        integrator.users.c_str());
    if (!c.held_to_bar) continue;
    if (c.law == ControlLaw::kPassive || c.law == ControlLaw::kNgoHongSmc) {
      const double bar = c.law == ControlLaw::kPassive ? kPassiveBar : kSmcBar;
      EXPECT_LE(d.angles_rad(), bar) << what;
      EXPECT_LE(d.trolley_m(), bar) << what;
    } else {
      ASSERT_TRUE(c.law == ControlLaw::kZhuKhayatiAsmc || c.law == ControlLaw::kProposedAsmc);
      const double bar =
          c.law == ControlLaw::kZhuKhayatiAsmc ? kZhuKhayatiMetricBar : kProposedMetricBar;
      EXPECT_TRUE(m.mismatches.empty())
          << what << ": a swing metric is null in one run only: " << m.mismatches.front();
      EXPECT_LE(m.max_swing(), bar) << what << ": worst " << m.worst_swing_metric;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(ShippedScenarios, IntegratorAccuracy, testing::ValuesIn(Cases()),
                         CaseName);

TEST(IntegratorAccuracyRules, TheComparisonSeesEveryCoordinateAndEveryMismatch) {
  // The bar can fail: a trajectory off in one coordinate only, and a metric that is "never" in
  // one run and finite in the other, are both seen.
  TrajectoryRecorder a(2, false), b(2, false);
  SampleRecord r;
  for (int k = 0; k < 2; ++k) {
    r.t = 1e-3 * k;
    r.q = Vec4::Zero();
    a.OnSample(r);
    r.q[kY] = 3e-6 * k;
    b.OnSample(r);
  }
  const TrajectoryDifference d = CompareTrajectories(a, b);
  EXPECT_EQ(d.compared_samples, 2);
  EXPECT_DOUBLE_EQ(d.trolley_m(), 3e-6);
  EXPECT_DOUBLE_EQ(d.angles_rad(), 0.0);

  const std::vector<NamedMetric> run = {
      {"w0.t_red_0.02rad_s", 12.0}, {"w0.peak_swing_rad", 0.101}, {"w0.start_s", 0.0}};
  const std::vector<NamedMetric> ref = {
      {"w0.t_red_0.02rad_s", std::nullopt}, {"w0.peak_swing_rad", 0.1}, {"w0.start_s", 1.0}};
  const MetricComparison m = CompareMetrics(run, ref);
  ASSERT_EQ(m.mismatches.size(), 1u);
  EXPECT_EQ(m.mismatches[0], "w0.t_red_0.02rad_s");
  EXPECT_NEAR(m.max_swing_comparable, 0.01, 1e-12);
  EXPECT_EQ(m.worst_swing_metric, "w0.peak_swing_rad");
  EXPECT_TRUE(std::isinf(m.max_swing()));
}

}  // namespace
}  // namespace cranebench
