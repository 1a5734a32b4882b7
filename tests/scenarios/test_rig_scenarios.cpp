// Scenario keys of issue 7 through real files: ship models `spectrum` and `table`, `sensors` and
// `actuator`; the shipped rig-harsh and scenarios/examples/ load and run; every refusal is checked
// by its full message (file, JSON pointer, reason, and for a CSV its line and column).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "plant/ship_table.hpp"
#include "scenarios/reader/scenario.hpp"
#include "support/errors.hpp"
#include "support/scratch_dir.hpp"

namespace cranebench {
namespace {

namespace fs = std::filesystem;

using test_support::ErrorOf;
using test_support::kNoError;

class RigScenarioFiles : public test_support::ScratchTest {
 protected:
  std::string ScenarioError(const std::string& text, const std::vector<std::string>& sets = {}) {
    const std::string path = Write("s.json", text);
    return ErrorOf([&] { (void)LoadScenario(path, sets); });
  }
  // A CSV record of a still ship at 10 Hz over [start, end].
  std::string StillRecord(double start, double end) {
    std::string text = "t,roll,pitch\n";
    for (long i = std::lround(start * 10); i <= std::lround(end * 10); ++i) {
      text += std::to_string(static_cast<double>(i) / 10.0) + ",0,0\n";
    }
    return text;
  }
};

const fs::path kShipped = fs::path(CRANEBENCH_SOURCE_DIR) / "scenarios";

TEST_F(RigScenarioFiles, ShippedRigScenarioAndExamplesLoadAndRunBriefly) {
  std::vector<fs::path> files = {kShipped / "rig-harsh.json"};
  for (const auto& entry : fs::directory_iterator(kShipped / "examples")) {
    if (entry.path().extension() == ".json") files.push_back(entry.path());
  }
  ASSERT_GE(files.size(), 7u);
  for (const fs::path& file : files) {
    SCOPED_TRACE(file.string());
    const Scenario s = LoadScenario(file, {"/simulation/duration_s=0.5"});
    EXPECT_FALSE(s.description.empty());
    const GainSet gains = LoadGainSet(s.gains_ref, file.parent_path(), s.gain_overrides);
    const Plant plant(s.plant, s.ship, s.disturbances);
    for (ControlLaw law : s.controllers) {
      const RunOutcome o = RunClosedLoop(MakeProblem(s, plant, law, gains), nullptr);
      EXPECT_EQ(o.status, RunStatus::kOk) << ControlLawName(law) << ": " << o.reason;
    }
  }
}

TEST_F(RigScenarioFiles, ExamplesCarryWhatTheySay) {
  const Scenario spectrum = LoadScenario(kShipped / "examples" / "jonswap-ss3.json");
  EXPECT_FALSE(spectrum.ship.still());
  EXPECT_EQ(spectrum.ship.roll().harmonics.size(), 200u);
  EXPECT_EQ(spectrum.ship.heave().harmonics.size(), 200u);
  EXPECT_EQ(spectrum.ship.table(), nullptr);
  // The same file gives the same sea.
  const Scenario again = LoadScenario(kShipped / "examples" / "jonswap-ss3.json");
  EXPECT_EQ(again.ship.Sample(12.3).pitch_acc, spectrum.ship.Sample(12.3).pitch_acc);

  const Scenario table = LoadScenario(kShipped / "examples" / "table-harmonic.json");
  ASSERT_NE(table.ship.table(), nullptr);
  EXPECT_EQ(table.ship.table()->rows(), 2041u);
  EXPECT_EQ(table.ship_table_file, (kShipped / "examples" / "ss3-record.csv").string());
  // The 20 Hz record against the analytic Sea State 3 of c1-waves: at 20 Hz the spline's bounds
  // (5/384 h⁴, 3/8 h² times Σ A ω⁴ = 0.067 rad/s⁴) are 5e-9 rad and 6e-5 rad/s²; the 9 printed
  // digits add ~1e-10 rad, amplified to ~3e-7 rad/s² in the acceleration.
  const Scenario c1 = LoadScenario(kShipped / "c1-waves.json");
  for (double t = 0.0; t <= 100.0; t += 0.731) {
    const ShipState a = table.ship.Sample(t), b = c1.ship.Sample(t);
    EXPECT_NEAR(a.roll, b.roll, 2e-8) << t;
    EXPECT_NEAR(a.pitch_rate, b.pitch_rate, 1e-6) << t;
    EXPECT_NEAR(a.roll_acc, b.roll_acc, 1.2e-4) << t;
  }

  const Scenario noisy = LoadScenario(kShipped / "examples" / "noisy-sensors.json");
  EXPECT_EQ(noisy.sensors.quantization[kDelta], 1.534e-3);
  EXPECT_EQ(noisy.sensors.noise_std[kX], 5e-6);
  EXPECT_EQ(noisy.sensors.ship_noise_std_rad, 5e-4);
  EXPECT_EQ(noisy.sensors.seed, 1u);
  const Scenario rate = LoadScenario(kShipped / "examples" / "rate-limited.json");
  EXPECT_EQ(rate.actuator.rate_limit_N_per_s, 20000.0);
  const fs::path delayed_file = kShipped / "examples" / "delayed-actuator.json";
  const Scenario delayed = LoadScenario(delayed_file);
  EXPECT_EQ(LoadGainSet(delayed.gains_ref, delayed_file.parent_path(), delayed.gain_overrides)
                .gains.delay_samples,
            1);
  const Scenario rig = LoadScenario(kShipped / "rig-harsh.json");
  EXPECT_EQ(rig.plant.payload_mass_kg, 1.4);  // harsh's uncertainty kept
  EXPECT_EQ(rig.plant.swing_damping_Nmsprad, 0.004);
  EXPECT_EQ(rig.nominal.swing_damping_Nmsprad, 0.0);  // the controllers do not know
  EXPECT_EQ(rig.window_starts_s, (std::vector<double>{0.0, 50.0}));
  // MakeProblem hands sensors and actuator to the closed loop.
  const Plant plant(rig.plant, rig.ship, rig.disturbances);
  const ClosedLoopProblem p =
      MakeProblem(rig, plant, ControlLaw::kNgoHongSmc, LoadGainSet("paper-saturated"));
  EXPECT_EQ(p.sensors.quantization, rig.sensors.quantization);
  EXPECT_EQ(p.sensors.velocity_filter_hz, 20.0);
  EXPECT_FALSE(std::isfinite(p.actuator.rate_limit_N_per_s));
}

TEST_F(RigScenarioFiles, SpectrumKeysAndTheirRefusals) {
  const std::string p = Path("s.json");
  // Everything has a default: "model": "spectrum" alone is the sea state 3 JONSWAP with no
  // response, a still ship.
  {
    const std::string path = Write("s.json", R"({ "ship": { "model": "spectrum" } })");
    EXPECT_TRUE(LoadScenario(path).ship.still());
  }
  {
    const std::string path = Write("s.json", R"({ "ship": { "model": "spectrum",
      "spectrum": { "type": "pierson-moskowitz", "hs_m": 1.0, "tp_s": 9, "components": 50,
                    "min_frequency_hz": 0.05, "max_frequency_hz": 0.4, "seed": 9 },
      "pitch": { "natural_period_s": 7, "damping_ratio": 0.3, "gain_deg_per_m": 2.0 } } })");
    const Scenario s = LoadScenario(path);
    ASSERT_EQ(s.ship.pitch().harmonics.size(), 50u);
    EXPECT_TRUE(s.ship.roll().harmonics.empty());
    EXPECT_GE(s.ship.pitch().harmonics.front().frequency_hz, 0.05);
    EXPECT_LT(s.ship.pitch().harmonics.back().frequency_hz, 0.4);
  }
  EXPECT_EQ(ScenarioError(R"({ "ship": { "model": "spectrum",
      "spectrum": { "type": "pierson-moskowitz", "gamma": 3.3 } } })"),
            p + ":/ship/spectrum/gamma: applies to the jonswap spectrum only");
  EXPECT_EQ(ScenarioError(R"({ "ship": { "model": "spectrum", "spectrum": { "hs_m": -1 } } })"),
            p + ":/ship/spectrum/hs_m: must be > 0, got -1");
  EXPECT_EQ(ScenarioError(
                R"({ "ship": { "model": "spectrum", "spectrum": { "type": "bretschneider" } } })"),
            p + ":/ship/spectrum/type: expected one of 'jonswap', 'pierson-moskowitz', got "
                "'bretschneider'");
  EXPECT_EQ(
      ScenarioError(R"({ "ship": { "model": "spectrum",
      "spectrum": { "min_frequency_hz": 0.5, "max_frequency_hz": 0.2 } } })"),
      p + ":/ship/spectrum/max_frequency_hz: must be above min_frequency_hz (0.5 Hz), got 0.2");
  EXPECT_EQ(ScenarioError(R"({ "ship": { "model": "spectrum",
      "roll": { "natural_period_s": 8, "gain_deg_per_m": 2 } } })"),
            p + ":/ship/roll: missing required key 'damping_ratio'");
  EXPECT_EQ(ScenarioError(R"({ "ship": { "model": "spectrum",
      "heave": { "natural_period_s": 8, "damping_ratio": 0, "gain_m_per_m": 1 } } })"),
            p + ":/ship/heave/damping_ratio: must be > 0, got 0");
  const std::string huge = ScenarioError(R"({ "ship": { "model": "spectrum",
      "roll": { "natural_period_s": 8, "damping_ratio": 0.05, "gain_deg_per_m": 40 } } })");
  EXPECT_EQ(
      huge.rfind(p + ":/ship/roll: roll amplitude bound (sum of the component amplitudes) ", 0), 0u)
      << huge;
  EXPECT_NE(huge.find(" deg must stay below 60 deg"), std::string::npos) << huge;
  // The harmonics keys are not spectrum keys, and vice versa.
  EXPECT_EQ(ScenarioError(R"({ "ship": { "model": "spectrum", "roll_deg": { "offset": 1 } } })"),
            p + ":/ship/roll_deg: is a key of ship model 'harmonics', not of 'spectrum' (a model "
                "set in a file drops the inherited keys of the previous one)");
  EXPECT_EQ(ScenarioError(R"({ "ship": { "model": "harmonics",
      "roll": { "natural_period_s": 8, "damping_ratio": 0.1, "gain_deg_per_m": 1 } } })"),
            p + ":/ship/roll: is a key of ship model 'spectrum', not of 'harmonics' (a model set "
                "in a file drops the inherited keys of the previous one)");
}

TEST_F(RigScenarioFiles, TableFileIsRelativeToTheFileThatNamesItAndCoversTheRun) {
  Write("records/parent.json", R"({ "ship": { "model": "table",
      "table": { "file": "rec.csv", "units": "deg" } }, "simulation": { "duration_s": 10 } })");
  Write("records/rec.csv", StillRecord(-0.5, 10.0));
  const std::string child = Write("child.json", R"({ "extends": "records/parent.json" })");
  const Scenario s = LoadScenario(child);
  ASSERT_NE(s.ship.table(), nullptr);
  EXPECT_EQ(s.ship_table_file, Path("records/rec.csv"));
  EXPECT_FALSE(s.ship.still());

  // Too short for the run: the file, the last line, the duration. Named at the pointer of "file"
  // in the file that set it.
  EXPECT_EQ(ErrorOf([&] { (void)LoadScenario(child, {"/simulation/duration_s=20"}); }),
            Path("records/parent.json") + ":/ship/table/file: '" + Path("records/rec.csv") +
                "' ends at t = 10 s (line 107), before the end of the run (simulation/duration_s "
                "= 20 s)");
  Write("records/late.csv", StillRecord(1.0, 20.0));
  EXPECT_EQ(
      ErrorOf([&] { (void)LoadScenario(child, {"/ship/table/file=" + Path("records/late.csv")}); }),
      "--set:/ship/table/file: '" + Path("records/late.csv") +
          "' starts at t = 1 s (line 2), after the start of the run (t = 0)");
  // A --set path is relative to the working directory: here an absolute one.
  EXPECT_EQ(ErrorOf([&] { (void)LoadScenario(child, {"/ship/table/file=nowhere.csv"}); }),
            "--set:/ship/table/file: cannot open 'nowhere.csv': No such file or directory");
}

TEST_F(RigScenarioFiles, TableRefusalsNameTheCsvLineAndColumn) {
  const std::string p = Path("s.json");
  const std::string scenario = R"({ "ship": { "model": "table",
      "table": { "file": "r.csv", "units": "rad" } }, "simulation": { "duration_s": 0.3 } })";
  const std::string csv = Path("r.csv");
  auto with_csv = [&](const std::string& text) {
    Write("r.csv", text);
    return ScenarioError(scenario);
  };
  EXPECT_EQ(with_csv("0,0,0\n0.1,0,0\n0.2,0,0\n0.3,0,0\n"), kNoError);
  EXPECT_EQ(with_csv("0,0,0\n0.1,0,0\n0.1,0,0\n0.2,0,0\n0.3,0,0\n"),
            p + ":/ship/table/file: '" + csv +
                "' line 3, column 1 (t): duplicate time 0.1 s (also on line 2)");
  EXPECT_EQ(with_csv("0,0,0\n0.1,0,0\n0.05,0,0\n0.3,0,0\n"),
            p + ":/ship/table/file: '" + csv +
                "' line 3, column 1 (t): time 0.05 s is before 0.1 s on line 2: times must "
                "increase");
  EXPECT_EQ(with_csv("0,0,0\n0.25,0,0\n0.5,0,0\n0.75,0,0\n"),
            p + ":/ship/table/file: '" + csv +
                "' line 2, column 1 (t): gap of 0.25 s after t = 0 s (line 1) exceeds "
                "max_gap_s = 0.1 s");
  EXPECT_EQ(
      with_csv("0,0,0\n0.1,NaN,0\n0.2,0,0\n0.3,0,0\n"),
      p + ":/ship/table/file: '" + csv + "' line 2, column 2 (roll): not a finite number: 'NaN'");
  EXPECT_EQ(with_csv("0,0,0\n0.1,0,0\n0.2,0,0\n"),
            p + ":/ship/table/file: '" + csv +
                "' too few rows: 3, a cubic spline with not-a-knot ends needs at least 4");
  const std::string steep = with_csv("0,0,0\n0.1,0,0\n0.2,0,0\n0.3,0,1.2\n");
  EXPECT_EQ(steep.rfind(p + ":/ship/table/file: '" + csv + "': |pitch| reaches 68.75", 0), 0u)
      << steep;
  EXPECT_NE(steep.find(" deg, must stay below 60 deg"), std::string::npos) << steep;
  Write("r.csv", "0,0,0\n0.25,0,0\n0.5,0,0\n0.75,0,0\n");
  EXPECT_EQ(ScenarioError(R"({ "ship": { "model": "table",
      "table": { "file": "r.csv", "units": "rad", "max_gap_s": 0.25 } },
      "simulation": { "duration_s": 0.3 } })"),
            kNoError);
  EXPECT_EQ(ScenarioError(R"({ "ship": { "model": "table", "table": { "file": "r.csv" } } })"),
            p + ":/ship/table: missing required key 'units'");
  EXPECT_EQ(ScenarioError(R"({ "ship": { "model": "table" } })"),
            p + ":/ship: missing required key 'table'");
  EXPECT_EQ(ScenarioError(R"({ "ship": { "model": "table",
      "table": { "file": "r.csv", "units": "grad" } } })"),
            p + ":/ship/table/units: expected one of 'deg', 'rad', got 'grad' (did you mean "
                "'rad'?)");
}

TEST_F(RigScenarioFiles, SensorAndActuatorKeysAndTheirRefusals) {
  const std::string p = Path("s.json");
  {
    const std::string path = Write("s.json", R"({ "sensors": {
        "quantization": { "theta_rad": 0.001 }, "noise_std": { "y_m": 1e-5 },
        "velocity_filter_hz": 40, "seed": 12 }, "actuator": { "rate_limit_N_per_s": 5000 } })");
    const Scenario s = LoadScenario(path);
    EXPECT_EQ(s.sensors.quantization, Vec4(0, 0, 0, 0.001));
    EXPECT_EQ(s.sensors.noise_std, Vec4(0, 1e-5, 0, 0));
    EXPECT_EQ(s.sensors.velocity_filter_hz, 40.0);
    EXPECT_EQ(s.sensors.seed, 12u);
    EXPECT_TRUE(s.sensors.EstimatesVelocity(kTheta));
    EXPECT_FALSE(s.sensors.EstimatesVelocity(kX));
    EXPECT_EQ(s.actuator.rate_limit_N_per_s, 5000.0);
  }
  EXPECT_EQ(ScenarioError(R"({ "sensors": { "quantization": { "delta_rad": -1 } } })"),
            p + ":/sensors/quantization/delta_rad: must be >= 0, got -1");
  EXPECT_EQ(ScenarioError(R"({ "sensors": { "noise_std": { "x": 1 } } })"),
            p + ":/sensors/noise_std/x: unknown key 'x'");
  EXPECT_EQ(ScenarioError(R"({ "sensors": { "velocity_filter_hz": 600 } })"),
            p + ":/sensors/velocity_filter_hz: must be > 0 and below the Nyquist frequency 500 "
                "Hz, got 600");
  // The Nyquist limit follows the scenario's sample period.
  EXPECT_EQ(ScenarioError(R"({ "sensors": { "velocity_filter_hz": 300 },
      "simulation": { "sample_period_s": 0.002 } })"),
            p + ":/sensors/velocity_filter_hz: must be > 0 and below the Nyquist frequency 250 "
                "Hz, got 300");
  EXPECT_EQ(ScenarioError(R"({ "sensors": { "seed": -1 } })").rfind(p + ":/sensors/seed: ", 0), 0u);
  EXPECT_EQ(ScenarioError(R"({ "actuator": { "rate_limit_N_per_s": 0 } })"),
            p + ":/actuator/rate_limit_N_per_s: must be > 0 (inf = no limit), got 0");
  EXPECT_EQ(ScenarioError(R"({ "actuator": { "delay_samples": 1 } })"),
            p + ":/actuator/delay_samples: unknown key 'delay_samples'");
}

}  // namespace
}  // namespace cranebench
