// Extreme and hostile values (issue 8), table-driven through the real pipeline (LoadScenario or
// LoadSweep, then RunBatch): tiny and huge physical parameters, zero and negative durations, a
// sample period longer than the run, numbers that overflow a double, NaN and infinity through
// --set, a day-long run traced at the full rate, sweep grids beyond the point cap. Each case
// either runs (status ok, or failed as data with its reason) or is refused with the message
// naming the file, the JSON pointer and the reason; none crashes or hangs (each run is 1 s of
// simulated time and the slowest takes well under a second on this machine).
#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "harness/batch/batch.hpp"
#include "harness/batch/sweep.hpp"
#include "support/errors.hpp"
#include "support/scratch_dir.hpp"

namespace cranebench {
namespace {

namespace fs = std::filesystem;
using test_support::ErrorOf;

struct Case {
  std::string name;
  std::vector<std::string> sets;  // --set overrides of c1-waves (after duration_s = 1)
  std::string refused = {};       // the InputError message; empty: the case runs
  std::string reason = {};        // when it runs: the ngo-hong-smc run's reason prefix ("" = ok)
  int trace_every = 0;
};

const std::string kSet = "--set:";

std::vector<Case> Cases() {
  const std::string c1 = (ShippedDataDir() / "c1-waves.json").string();
  const std::string diverges = "swing angle beyond 1.45 rad (divergence)";
  return {
      // Masses.
      {"payload_1e-300_kg", {"/plant/payload_mass_kg=1e-300"}, "", ""},
      {"payload_1e6_kg", {"/plant/payload_mass_kg=1e6"}, "", ""},
      {"payload_above_1e6_kg",
       {"/plant/payload_mass_kg=1.5e6"},
       kSet + "/plant/payload_mass_kg: must be <= 1e+06 (a heavy-lift container), got 1500000"},
      {"payload_zero",
       {"/plant/payload_mass_kg=0"},
       kSet + "/plant/payload_mass_kg: must be > 0, got 0"},
      // Below the smallest double: refused as written (it said "must be > 0, got 0").
      {"payload_underflows_to_zero",
       {"/plant/payload_mass_kg=1e-999"},
       kSet + "/plant/payload_mass_kg: in the value: number 1e-999 underflows: it is below the "
              "smallest double (about 4.9e-324) and would be read as 0"},
      {"trolley_1e-6_kg", {"/plant/trolley_mass_kg=1e-6"}, "", diverges},
      {"trolley_1e7_kg", {"/plant/trolley_mass_kg=1e7"}, "", ""},
      {"trolley_above_1e7_kg",
       {"/plant/trolley_mass_kg=2e7"},
       kSet + "/plant/trolley_mass_kg: must be <= 1e+07 (a gantry trolley), got 2e+07"},
      // Rope, height, gravity.
      {"rope_1e-6_m", {"/plant/rope_length_m=1e-6"}, "", diverges},
      {"rope_1e-300_m",
       {"/plant/rope_length_m=1e-300"},
       "",
       "solver: CVODE failed at t = 0: CV_FIRST_RHSFUNC_ERR"},
      {"rope_1e3_m", {"/plant/rope_length_m=1e3"}, "", ""},
      {"rope_above_1e3_m",
       {"/plant/rope_length_m=1001"},
       kSet + "/plant/rope_length_m: must be <= 1000 (a hoisting rope), got 1001"},
      {"rope_negative",
       {"/plant/rope_length_m=-0.3"},
       kSet + "/plant/rope_length_m: must be > 0, got -0.3"},
      {"height_1e-300_m", {"/plant/crane_height_m=1e-300"}, "", ""},
      {"height_1e3_m", {"/plant/crane_height_m=1e3"}, "", diverges},
      {"gravity_1e-300", {"/plant/gravity_mps2=1e-300"}, "", diverges},
      {"gravity_1e3", {"/plant/gravity_mps2=1e3"}, "", ""},
      {"gravity_negative",
       {"/plant/gravity_mps2=-9.81"},
       kSet + "/plant/gravity_mps2: must be > 0, got -9.81"},
      // Friction and damping: stiff beyond what CVODE's per-sample step budget covers.
      {"coulomb_1e6_N",
       {"/plant/trolley_coulomb_friction_N=1e6"},
       "",
       // The failure time of this stiff case moves with rounding (4.6e-5 before the block solve
       // of M, 4.7e-5 with it); the prefix pins both the solver's refusal and its moment.
       "solver: CVODE failed at t = 4.7"},
      {"swing_damping_1e9",
       {"/plant/swing_damping_Nmsprad=1e9"},
       "",
       "solver: CVODE failed at t = 9.4"},
      {"viscous_negative",
       {"/plant/trolley_viscous_friction_Nspm=-1"},
       kSet + "/plant/trolley_viscous_friction_Nspm: must be >= 0, got -1"},
      {"coulomb_smoothing_1e-12", {"/plant/coulomb_smoothing_mps=1e-12"}, "", ""},
      // Numbers a double cannot hold, NaN and infinity.
      {"overflow_1e999",
       {"/plant/payload_mass_kg=1e999"},
       kSet + "/plant/payload_mass_kg: in the value: number out of range at line 1, column 5: "
              "number overflow parsing '1e999'"},
      {"overflow_minus_1e999",
       {"/simulation/duration_s=-1e999"},
       kSet + "/simulation/duration_s: in the value: number out of range at line 1, column 6: "
              "number overflow parsing '-1e999'"},
      {"nan",
       {"/plant/payload_mass_kg=NaN"},
       kSet + "/plant/payload_mass_kg: expected a number, got string"},
      {"infinity",
       {"/plant/rope_length_m=Infinity"},
       kSet + "/plant/rope_length_m: expected a number, got string"},
      {"minus_inf",
       {"/plant/gravity_mps2=-inf"},
       kSet + "/plant/gravity_mps2: expected a number, got string"},
      // Durations and sample periods.
      {"duration_zero",
       {"/simulation/duration_s=0"},
       kSet + "/simulation/duration_s: must be > 0, got 0"},
      {"duration_negative",
       {"/simulation/duration_s=-5"},
       kSet + "/simulation/duration_s: must be > 0, got -5"},
      {"duration_below_one_sample",
       {"/simulation/duration_s=1e-4"},
       c1 + ":/simulation/sample_period_s: must not exceed duration_s (1e-04 s), got 0.001"},
      {"sample_period_above_duration",
       {"/simulation/sample_period_s=2"},
       kSet + "/simulation/sample_period_s: must not exceed duration_s (1 s), got 2"},
      {"sample_period_1e-300",
       {"/simulation/sample_period_s=1e-300"},
       kSet + "/simulation/duration_s: more than 1e8 samples (1 s at 1e-300 s): refused"},
      {"duration_1e300",
       {"/simulation/duration_s=1e300"},
       kSet + "/simulation/duration_s: more than 1e8 samples (1e+300 s at 0.001 s): refused"},
      // A day at the full trace rate: ~50 GiB, refused before any run.
      {"day_at_full_trace_rate",
       {"/simulation/duration_s=1e5"},
       c1 + ":/simulation/duration_s: the runs in flight would hold about 49.9 GiB of samples in "
            "memory (1 run(s) at once, up to 100000001 samples each, traced every 1 sample(s)), "
            "above the limit of 8.0 GiB: shorten the run, raise --trace-every (0 = no traces) or "
            "lower --jobs",
       "",
       1},
      // Gains and the actuator.
      {"force_limit_1e308", {"/gain_overrides/force_limit_N=1e308"}, "", ""},
      {"lambda1_1e308", {"/gain_overrides/lambda1=[1e308,1e308]"}, "", ""},
      {"delay_10000_samples", {"/gain_overrides/delay_samples=10000"}, "", ""},
      {"delay_beyond_int",
       {"/gain_overrides/delay_samples=1e12"},
       kSet + "/gain_overrides/delay_samples: expected an integer in [-2147483648, 2147483647], "
              "got 1e+12"},
      {"relative_tolerance_1e-300",
       {"/simulation/integrator/relative_tolerance=1e-300"},
       kSet + "/simulation/integrator/relative_tolerance: must be >= 1e-15 (below double "
              "precision), got 1e-300"},
  };
}

class ExtremeValues : public test_support::ScratchTest,
                      public ::testing::WithParamInterface<Case> {};

TEST_P(ExtremeValues, RunsOrIsRefusedNamingTheField) {
  const Case& c = GetParam();
  std::vector<std::string> sets = {"/simulation/duration_s=1"};
  sets.insert(sets.end(), c.sets.begin(), c.sets.end());
  BatchSettings settings;
  settings.controllers = {ControlLaw::kNgoHongSmc};
  settings.jobs = 1;
  settings.out_dir = dir_ / "out";
  settings.trace_every = c.trace_every;
  settings.write_traces_file = c.trace_every > 0;
  std::optional<BatchResult> result;
  const std::string error = ErrorOf([&] {
    const Scenario sc = LoadScenario(ShippedDataDir() / "c1-waves.json", sets);
    result = RunBatch({sc}, settings);
  });
  if (!c.refused.empty()) {
    EXPECT_EQ(error, c.refused);
    EXPECT_FALSE(fs::exists(dir_ / "out")) << "a refused input wrote outputs";
    return;
  }
  ASSERT_TRUE(result.has_value()) << error;
  ASSERT_EQ(result->runs.size(), 1u);
  const RunOutcome& o = result->runs[0].outcome;
  if (c.reason.empty()) {
    EXPECT_EQ(o.status, RunStatus::kOk) << o.reason;
    EXPECT_EQ(o.samples, 1001);
    // Ran correctly: finite metrics, the swing inside the divergence bound.
    ASSERT_FALSE(result->runs[0].metrics.windows.empty());
    const std::optional<double> peak = result->runs[0].metrics.windows[0].peak_swing_rad;
    ASSERT_TRUE(peak.has_value());
    EXPECT_TRUE(std::isfinite(*peak));
    EXPECT_LT(*peak, 1.45);
  } else {
    EXPECT_EQ(o.status, RunStatus::kFailed);
    EXPECT_EQ(o.reason.rfind(c.reason, 0), 0u) << o.reason;
    EXPECT_TRUE(std::isfinite(o.failure_time_s));
    EXPECT_LE(o.failure_time_s, 1.0);
  }
  EXPECT_TRUE(fs::is_regular_file(result->metrics_json));
}

INSTANTIATE_TEST_SUITE_P(Table, ExtremeValues, ::testing::ValuesIn(Cases()),
                         [](const ::testing::TestParamInfo<Case>& param_info) {
                           std::string name = param_info.param.name;
                           for (char& ch : name) {
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           }
                           return name;
                         });

// Files: a number that overflows a double inside a scenario file, and sweep grids beyond the
// 1e6-point cap (a product of axes, a linspace count, a random sample count).
class ExtremeFiles : public test_support::ScratchTest {};

TEST_F(ExtremeFiles, ANumberBeyondADoubleInAFileNamesItsPointer) {
  const std::string f =
      Write("s.json", R"({ "extends": "c1-waves", "plant": { "rope_length_m": 1e999 } })");
  EXPECT_EQ(ErrorOf([&] { (void)LoadScenario(f); }),
            f + ":/plant/rope_length_m: number out of range at line 1, column 58: number "
                "overflow parsing '1e999'");
}

TEST_F(ExtremeFiles, SweepGridsBeyondTheCapAreRefusedBeforeExpanding) {
  const std::string product = Write("product.json",
                                    R"({"base": "c1-waves", "axes": [
           {"pointer": "/plant/payload_mass_kg", "linspace": [0.5, 2.0, 1000]},
           {"pointer": "/plant/rope_length_m", "linspace": [0.1, 1.0, 1001]}]})");
  EXPECT_EQ(ErrorOf([&] { (void)LoadSweep(product); }),
            product + ":/axes: the sweep has more than 1000000 points");
  const std::string linspace = Write("linspace.json",
                                     R"({"base": "c1-waves",
          "axes": [{"pointer": "/plant/payload_mass_kg", "linspace": [0.5, 2.0, 1e300]}]})");
  EXPECT_EQ(ErrorOf([&] { (void)LoadSweep(linspace); }),
            linspace +
                ":/axes/0/linspace/2: the number of values must be an integer in [1, "
                "1000000], got 1e+300");
  const std::string random =
      Write("random.json",
            R"({"base": "c1-waves", "axes": [{"pointer": "/plant/payload_mass_kg",
          "random": {"distribution": "uniform", "low": 0.5, "high": 2, "samples": 1e12}}]})");
  EXPECT_EQ(ErrorOf([&] { (void)LoadSweep(random); }),
            random + ":/axes/0/random/samples: must be in [1, 1000000], got 1000000000000");
}

}  // namespace
}  // namespace cranebench
