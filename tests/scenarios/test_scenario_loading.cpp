// LoadScenario and LoadGainSet through real files: the shipped set, extends resolution, --set
// overrides and every validation path, each checked by its full message (file, JSON pointer,
// reason), since the message is what a user sees.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "scenarios/reader/scenario.hpp"
#include "support/environment.hpp"
#include "support/errors.hpp"
#include "support/scratch_dir.hpp"

namespace cranebench {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using test_support::ErrorOf;
using test_support::kNoError;

const std::string kKnownControllers =
    " (known: proposed-asmc, zhu-khayati-asmc, ngo-hong-smc, passive); a law library is named by "
    "its path, or by <name> for <name>.so on CRANEBENCH_LAW_PATH or in the installed laws folder "
    "(`cranebench list` shows the folders)";

// " (shipped: paper, paper-saturated, ...)": every file in scenarios/gains/.
std::string ShippedGainList() {
  std::string known;
  for (const std::string& n : ShippedGainSetNames()) known += (known.empty() ? "" : ", ") + n;
  return " (shipped: " + known + ")";
}

// " (shipped: c1-waves, ...; a file needs a '/' or a .json suffix)": every scenario file of the
// data folder.
std::string ShippedScenarioList() {
  std::string known;
  for (const std::string& n : ShippedScenarioNames()) known += (known.empty() ? "" : ", ") + n;
  return " (shipped: " + known + "; a file needs a '/' or a .json suffix)";
}

// Each test in a fresh scratch directory (Write, Path, dir_).
class ScenarioFiles : public test_support::ScratchTest {
 protected:
  // The error of loading `text` as the scenario dir/s.json (with its gain set, as `validate`).
  std::string ScenarioError(const std::string& text, const std::vector<std::string>& sets = {}) {
    const std::string path = Write("s.json", text);
    return ErrorOf([&] {
      const Scenario s = LoadScenario(path, sets);
      (void)LoadGainSet(s);
    });
  }
  std::string GainError(const std::string& text) {
    const std::string path = Write("g.json", text);
    return ErrorOf([&] { (void)LoadGainSet(path); });
  }
};

// ---------------------------------------------------------------------------------------------
// The shipped files

TEST(ShippedScenarios, EveryShippedScenarioAndGainSetLoads) {
  ASSERT_EQ(PaperScenarioNames(),
            (std::vector<std::string>{"c1-waves", "c2-uncertainty", "c3-initial-swing", "c4-impact",
                                      "harsh"}));
  for (const std::string& name : PaperScenarioNames()) {
    SCOPED_TRACE(name);
    const Scenario s = LoadScenario(ShippedDataDir() / (name + ".json"));
    EXPECT_EQ(s.name, name);
    EXPECT_FALSE(s.description.empty());
    EXPECT_EQ(s.simulation.duration_s, 100.0);  // docs/design.md#scenarios: 100 s each
    EXPECT_EQ(s.sample_period_s, 1e-3);         // docs/design.md#controllers: T_s = 1 ms
    EXPECT_FALSE(s.ship.still());               // every condition has the Sea State 3 motion
    EXPECT_EQ(s.ship.roll().harmonics.size(), 2u);
    EXPECT_EQ(s.ship.pitch().harmonics.size(), 2u);
    EXPECT_EQ(s.controllers,
              (std::vector<ControlLaw>{ControlLaw::kProposedAsmc, ControlLaw::kZhuKhayatiAsmc,
                                       ControlLaw::kNgoHongSmc}));
    EXPECT_EQ(s.gains_ref, "paper-saturated");
    // The controllers keep the paper's rig in every condition.
    EXPECT_EQ(s.nominal.payload_mass_kg, 0.73);
    EXPECT_EQ(s.nominal.rope_length_m, 0.32);
    EXPECT_FALSE(s.resolved.contains("extends"));
  }
  const GainSet paper = LoadGainSet("paper");
  EXPECT_EQ(paper.name, "paper");
  EXPECT_EQ(paper.gains.surface.lambda1, Vec2(220, 150));  // (37)
  EXPECT_EQ(paper.gains.surface.lambda2, Vec2(1e-4, -1e-4));
  EXPECT_EQ(paper.gains.surface.lambda3, Vec2(21, -16));
  EXPECT_EQ(paper.gains.k_smc_N, Vec2(80, 150));  // (39)
  EXPECT_EQ(paper.gains.kappa, Vec2(4, 1.5));
  EXPECT_EQ(paper.gains.k_star_initial_N, 0.1);
  EXPECT_EQ(paper.gains.alpha, 3.0);
  EXPECT_EQ(paper.gains.beta_N, 5.0);
  EXPECT_EQ(paper.gains.epsilon_factor, 4.0);
  EXPECT_TRUE(std::isinf(paper.gains.force_limit_N));
  EXPECT_TRUE(std::isinf(paper.gains.k_star_min_N) && paper.gains.k_star_min_N < 0);
  const GainSet saturated = LoadGainSet("paper-saturated");
  EXPECT_EQ(saturated.gains.force_limit_N, 50.0);
  EXPECT_EQ(saturated.gains.k_star_min_N, 0.0);
  EXPECT_EQ(saturated.gains.surface.lambda1, Vec2(220, 150));  // inherited from paper
  EXPECT_FALSE(saturated.resolved.contains("extends"));
}

TEST(ShippedScenarios, EachConditionChangesOnlyWhatItSays) {
  const Scenario c1 = LoadScenario(ShippedDataDir() / "c1-waves.json");
  EXPECT_EQ(c1.plant.payload_mass_kg, 0.73);
  EXPECT_EQ(c1.plant.rope_length_m, 0.32);
  EXPECT_EQ(c1.initial_state, (Vec8() << 0.3, 0, 0, 0, 0, 0, 0, 0).finished());  // (36)
  EXPECT_TRUE(c1.disturbances.payload_pulses.empty());
  EXPECT_EQ(c1.window_starts_s, (std::vector<double>{0.0}));

  const Scenario c2 = LoadScenario(ShippedDataDir() / "c2-uncertainty.json");
  EXPECT_EQ(c2.plant.payload_mass_kg, 1.4);
  EXPECT_EQ(c2.plant.rope_length_m, 0.2);
  EXPECT_EQ(c2.plant.trolley_mass_kg, 3.0);  // merged from c1
  EXPECT_EQ(c2.initial_state[kDelta], 0.0);

  const Scenario c3 = LoadScenario(ShippedDataDir() / "c3-initial-swing.json");
  EXPECT_EQ(c3.plant.payload_mass_kg, 0.73);
  EXPECT_EQ(c3.initial_state[kX], 0.3);
  EXPECT_EQ(c3.initial_state[kDelta], 0.25);
  EXPECT_EQ(c3.initial_state[kTheta], -0.45);

  const Scenario c4 = LoadScenario(ShippedDataDir() / "c4-impact.json");
  ASSERT_EQ(c4.disturbances.payload_pulses.size(), 1u);
  EXPECT_EQ(c4.window_starts_s, (std::vector<double>{0.0, 50.0}));
}

// harsh = c2 + c3 + c4 (the paper's Fig. 5).
TEST(ShippedScenarios, HarshHasAllFourConditions) {
  const Scenario h = LoadScenario(ShippedDataDir() / "harsh.json");
  EXPECT_EQ(h.plant.payload_mass_kg, 1.4);
  EXPECT_EQ(h.plant.rope_length_m, 0.2);
  EXPECT_EQ(h.nominal.payload_mass_kg, 0.73);
  EXPECT_EQ(h.nominal.rope_length_m, 0.32);
  EXPECT_EQ(h.initial_state[kX], 0.3);
  EXPECT_EQ(h.initial_state[kY], 0.0);
  EXPECT_EQ(h.initial_state[kDelta], 0.25);
  EXPECT_EQ(h.initial_state[kTheta], -0.45);
  ASSERT_EQ(h.disturbances.payload_pulses.size(), 1u);
  const PayloadForcePulse& impact = h.disturbances.payload_pulses[0];
  EXPECT_EQ(impact.start_s, 50.0);
  EXPECT_EQ(impact.duration_s, 0.1);
  EXPECT_EQ(impact.shape, PulseShape::kHalfSine);
  EXPECT_EQ(impact.peak, Vec3(6.0, -6.0, 0.0));
  EXPECT_EQ(h.window_starts_s, (std::vector<double>{0.0, 50.0}));
  EXPECT_FALSE(h.ship.still());
  EXPECT_EQ(h.ship.roll().harmonics.size(), 2u);
  EXPECT_EQ(h.simulation.duration_s, 100.0);
}

// The shipped names are the files of the data folder, not a list kept by hand (which once left
// rig-harsh out of `list` and of the "unknown shipped scenario" message).
TEST(ShippedScenarios, NamesAreTheFilesOfTheDataFolder) {
  const std::vector<std::string> shipped = ShippedScenarioNames();
  EXPECT_NE(std::find(shipped.begin(), shipped.end(), "rig-harsh"), shipped.end());
  for (const std::string& name : PaperScenarioNames()) {
    EXPECT_NE(std::find(shipped.begin(), shipped.end(), name), shipped.end()) << name;
  }
  test_support::ScratchDir data;
  data.Write("b.json", "{}");
  data.Write("a.json", "{}");
  data.Write("scenario.schema.json", "{}");  // a JSON Schema is no scenario
  data.Write("notes.txt", "");
  data.Write("folder.json/x.json", "{}");  // a folder is no file
  data.Write("gains/g.json", "{}");
  ASSERT_EQ(::mkfifo(data.Path("fifo.json").c_str(), 0600), 0);  // named, and refused when used
  const test_support::ScopedEnvironment env("CRANEBENCH_DATA_DIR", data.string());
  EXPECT_EQ(ShippedScenarioNames(), (std::vector<std::string>{"a", "b", "fifo"}));
  EXPECT_EQ(ShippedGainSetNames(), std::vector<std::string>{"g"});
  EXPECT_EQ(ShippedNameList(ShippedKind::kScenario), "a, b, fifo");
  EXPECT_FALSE(FindShipped("scenario.schema", ShippedKind::kScenario));
  EXPECT_EQ(UnknownShippedReason("c", ShippedKind::kScenario),
            "unknown shipped scenario 'c' (shipped: a, b, fifo; a file needs a '/' or a .json "
            "suffix)");
}

// An unusable data folder is named, with why it is the one in use and what is wrong with it: the
// messages said "unknown shipped scenario 'c1-waves' (shipped: c1-waves, ...)" and "unknown gain
// set 'paper-saturated' (shipped: )".
TEST_F(ScenarioFiles, DataFolderProblemsNameTheFolderWhyAndWhat) {
  const std::string scenario = Write("s.json", R"({ "extends": "c1-waves" })");
  const auto error = [&](const std::string& data_dir) {
    const test_support::ScopedEnvironment env("CRANEBENCH_DATA_DIR", data_dir);
    return ErrorOf([&] { (void)LoadScenario(scenario); });
  };
  const std::string from = " (from CRANEBENCH_DATA_DIR)";
  EXPECT_EQ(error(Path("missing")), scenario +
                                        ":/extends: unknown shipped scenario 'c1-waves': "
                                        "the data folder '" +
                                        Path("missing") + "'" + from + " does not exist");
  EXPECT_EQ(
      error("missing-relative"),
      scenario +
          ":/extends: unknown shipped scenario 'c1-waves': the data folder "
          "'missing-relative' (from CRANEBENCH_DATA_DIR, relative to the working directory '" +
          fs::current_path().string() + "') does not exist");
  EXPECT_EQ(error(scenario), scenario +
                                 ":/extends: unknown shipped scenario 'c1-waves': the data "
                                 "folder '" +
                                 scenario + "'" + from + " is not a folder");
  fs::create_directories(Path("empty"));
  EXPECT_EQ(error(Path("empty")), scenario +
                                      ":/extends: unknown shipped scenario 'c1-waves': the "
                                      "data folder '" +
                                      Path("empty") + "'" + from + " holds no scenario (*.json)");
  fs::create_directories(Path("fifo"));
  ASSERT_EQ(::mkfifo(Path("fifo/c1-waves.json").c_str(), 0600), 0);
  EXPECT_EQ(error(Path("fifo")), scenario + ":/extends: shipped scenario 'c1-waves': '" +
                                     Path("fifo/c1-waves.json") + "' in the data folder '" +
                                     Path("fifo") + "'" + from +
                                     " is not a regular file (a FIFO or pipe)");

  // The gain set of a scenario named by path, in a data folder without gains/.
  const std::string own = Write("own/c1.json", "{}");
  const auto gains_error = [&](const std::string& data_dir) {
    const test_support::ScopedEnvironment env("CRANEBENCH_DATA_DIR", data_dir);
    return ErrorOf([&] { (void)LoadGainSet(LoadScenario(own)); });
  };
  EXPECT_EQ(gains_error(Path("own")),
            own + ":/gains: unknown shipped gain set 'paper-saturated': the data folder '" +
                Path("own") + "'" + from + " has no gains/ folder");
  fs::create_directories(Path("own/gains"));
  EXPECT_EQ(gains_error(Path("own")),
            own + ":/gains: unknown shipped gain set 'paper-saturated': the data folder '" +
                Path("own") + "'" + from + ": its gains/ folder holds no gain set (*.json)");
  fs::create_symlink("nowhere.json", Path("own/gains/paper-saturated.json"));
  EXPECT_EQ(gains_error(Path("own")),
            own + ":/gains: shipped gain set 'paper-saturated': '" +
                Path("own/gains/paper-saturated.json") + "' in the data folder '" + Path("own") +
                "'" + from + " is a symbolic link to 'nowhere.json', which does not exist");
}

// ---------------------------------------------------------------------------------------------
// extends

TEST_F(ScenarioFiles, ExtendsMergesObjectsAndReplacesArraysAndScalars) {
  Write("base.json", R"({
    "plant": { "payload_mass_kg": 1.0, "rope_length_m": 0.5 },
    "controllers": ["proposed-asmc", "ngo-hong-smc"],
    "simulation": { "duration_s": 10 }
  })");
  const std::string child = Write("child.json", R"({
    "extends": "base.json",
    "plant": { "rope_length_m": 0.4 },
    "controllers": ["passive"]
  })");
  const Scenario s = LoadScenario(child);
  EXPECT_EQ(s.name, "child");
  EXPECT_EQ(s.plant.payload_mass_kg, 1.0);  // merged from the parent
  EXPECT_EQ(s.plant.rope_length_m, 0.4);    // the child wins
  EXPECT_EQ(s.controllers, std::vector<ControlLaw>{ControlLaw::kPassive});  // replaced, not merged
  EXPECT_EQ(s.simulation.duration_s, 10.0);
  EXPECT_EQ(s.resolved["plant"], json({{"payload_mass_kg", 1.0}, {"rope_length_m", 0.4}}));
}

TEST_F(ScenarioFiles, ExtendsListIsAppliedInOrderWithResolvedParents) {
  Write("a.json", R"({ "plant": { "payload_mass_kg": 1.0, "rope_length_m": 0.5 } })");
  Write("b.json", R"({ "plant": { "payload_mass_kg": 2.0 }, "initial": { "delta_rad": 0.1 } })");
  const Scenario s = LoadScenario(Write("s.json", R"({ "extends": ["a.json", "b.json"] })"));
  EXPECT_EQ(s.plant.payload_mass_kg, 2.0);  // b after a
  EXPECT_EQ(s.plant.rope_length_m, 0.5);
  EXPECT_EQ(s.initial_state[kDelta], 0.1);

  // Each parent arrives resolved: c3 carries c1's plant and so undoes c2's (the reason harsh.json
  // extends c4 and repeats the c2, c3 changes instead of extending the list of three).
  const Scenario list =
      LoadScenario(Write("list.json", R"({ "extends": ["c2-uncertainty", "c3-initial-swing"] })"));
  EXPECT_EQ(list.plant.payload_mass_kg, 0.73);
  EXPECT_EQ(list.initial_state[kDelta], 0.25);
}

TEST_F(ScenarioFiles, ExtendsResolvesRelativePathsAndBareShippedNames) {
  Write("base/parent.json", R"({ "plant": { "payload_mass_kg": 1.1 } })");
  const Scenario relative =
      LoadScenario(Write("sub/child.json", R"({ "extends": "../base/parent.json" })"));
  EXPECT_EQ(relative.plant.payload_mass_kg, 1.1);

  // A bare name is a shipped scenario, whatever the folder of the extending file.
  const Scenario named = LoadScenario(
      Write("sub/named.json", R"({ "extends": "c4-impact", "simulation": { "duration_s": 60 } })"));
  EXPECT_FALSE(named.ship.still());
  EXPECT_EQ(named.disturbances.payload_pulses.size(), 1u);
  EXPECT_EQ(named.simulation.duration_s, 60.0);
  EXPECT_EQ(named.sample_period_s, 1e-3);  // the rest of c1's simulation section
  EXPECT_EQ(named.window_starts_s, (std::vector<double>{0.0, 50.0}));
}

TEST_F(ScenarioFiles, NullDeletesAnInheritedMember) {
  // "ship": null brings back the still ship; a null pulse list removes the impact and its window.
  const Scenario s = LoadScenario(Write("s.json", R"({
    "extends": "c4-impact",
    "ship": null,
    "disturbances": { "payload_pulses": null },
    "initial": { "x_m": null }
  })"));
  EXPECT_TRUE(s.ship.still());
  EXPECT_TRUE(s.disturbances.payload_pulses.empty());
  EXPECT_EQ(s.window_starts_s, (std::vector<double>{0.0}));
  EXPECT_EQ(s.initial_state[kX], 0.3);  // the default of (36)
  EXPECT_FALSE(s.resolved.contains("ship"));
}

TEST_F(ScenarioFiles, MissingExtendsTargetNamesTheReferringFile) {
  const std::string path = Write("s.json", R"({ "extends": "nowhere.json" })");
  EXPECT_EQ(ErrorOf([&] { LoadScenario(path); }),
            path + ":/extends: cannot open 'nowhere.json': No such file or directory");
  const std::string list = Write("l.json", R"({ "extends": ["c1-waves", "gone.json"] })");
  EXPECT_EQ(ErrorOf([&] { LoadScenario(list); }),
            list + ":/extends/1: cannot open 'gone.json': No such file or directory");
  const std::string bare = Write("b.json", R"({ "extends": "c9-unknown" })");
  EXPECT_EQ(ErrorOf([&] { LoadScenario(bare); }),
            bare + ":/extends: unknown shipped scenario 'c9-unknown'" + ShippedScenarioList());
  const std::string number = Write("n.json", R"({ "extends": 3 })");
  EXPECT_EQ(ErrorOf([&] { LoadScenario(number); }),
            number + ":/extends: extends must be a file name or a list of file names, got number");
}

TEST_F(ScenarioFiles, ExtendsCycleIsReported) {
  const std::string a = Write("a.json", R"({ "extends": "b.json" })");
  const std::string b = Write("b.json", R"({ "extends": "a.json" })");
  EXPECT_EQ(ErrorOf([&] { LoadScenario(a); }),
            b + ":/extends: cycle in extends: " + a + " -> " + b + " -> " + a);
  const std::string self = Write("self.json", R"({ "extends": "self.json" })");
  EXPECT_EQ(ErrorOf([&] { LoadScenario(self); }),
            self + ":/extends: cycle in extends: " + self + " -> " + self);
}

TEST_F(ScenarioFiles, MissingScenarioFile) {
  EXPECT_EQ(ErrorOf([&] { LoadScenario(Path("none.json")); }),
            Path("none.json") + ":/: cannot open file: No such file or directory");
}

// ---------------------------------------------------------------------------------------------
// Validation messages: a table of refused documents, each with its whole message. A case loads
// the scenario s.json and its gain set (as `validate` does), the gain set g.json, or the shipped
// c1-waves with --set overrides; the case's name starts with the group it belongs to.

enum class Loads { kScenario, kGainSet, kShippedC1 };

struct MessageCase {
  std::string name;
  std::string document;  // s.json or g.json ("" for kShippedC1)
  // ":/pointer: reason": the message names the loaded file (its path goes in front); any other
  // message ("--set:...", kNoError) is the whole expected text.
  std::string expected;
  Loads loads = Loads::kScenario;
  std::vector<std::string> sets = {};  // --set overrides
};

std::vector<MessageCase> MessageCases() {
  return {
      {"UnknownKeyWithSuggestion_plant_payload_mas_kg", R"({ "plant": { "payload_mas_kg": 1.0 } })",
       ":/plant/payload_mas_kg: unknown key 'payload_mas_kg' (did you mean 'payload_mass_kg'?)"},
      {"UnknownKeyWithSuggestion_simulaton", R"({ "simulaton": { "duration_s": 1 } })",
       ":/simulaton: unknown key 'simulaton' (did you mean 'simulation'?)"},
      {"UnknownKeyWithSuggestion_simulation_integrator_rtol",
       R"({ "simulation": { "integrator": { "rtol": 1e-6 } } })",
       ":/simulation/integrator/rtol: unknown key 'rtol'"},
      {"UnknownKeyWithSuggestion_disturbances_payload_pulses_0",
       R"({ "disturbances": { "payload_pulses": [
              { "start_s": 1, "duration_s": 0.1, "peak": [1, 2, 3] } ] } })",
       ":/disturbances/payload_pulses/0: missing required key 'peak_N'"},
      {"WrongType_plant_payload_mass_kg", R"({ "plant": { "payload_mass_kg": "heavy" } })",
       ":/plant/payload_mass_kg: expected a number, got string"},
      {"WrongType_plant", R"({ "plant": [1] })", ":/plant: expected an object, got array"},
      {"WrongType_reference_center_m", R"({ "reference": { "center_m": [0.3] } })",
       ":/reference/center_m: expected an array of 2 numbers, got 1 element"},
      {"WrongType_simulation_integrator_rk4_substeps",
       R"({ "simulation": { "integrator": { "rk4_substeps": 2.5 } } })",
       ":/simulation/integrator/rk4_substeps: expected an integer, got 2.5"},
      {"WrongType_simulation_integrator_reinit_on_input_change",
       R"({ "simulation": { "integrator": { "reinit_on_input_change": 1 } } })",
       ":/simulation/integrator/reinit_on_input_change: expected a boolean, got number"},
      {"WrongType_controllers", R"({ "controllers": "passive" })",
       ":/controllers: expected an array of strings, got string"},
      {"WrongType_reference_kind", R"({ "reference": { "kind": "square" } })",
       ":/reference/kind: expected one of 'circle', 'constant', 'move', got 'square'"},
      {"WrongType_simulation_integrator_method",
       R"({ "simulation": { "integrator": { "method": "adam" } } })",
       ":/simulation/integrator/method: expected one of 'adams', 'bdf', 'rk4', 'erk', "
       "'arkode-erk', got 'adam' (did you mean 'adams'?)"},
      {"WrongType_gain_overrides", R"({ "gain_overrides": [] })",
       ":/gain_overrides: must be an object"},
      {"OutOfRange_plant_payload_mass_kg", R"({ "plant": { "payload_mass_kg": -1 } })",
       ":/plant/payload_mass_kg: must be > 0, got -1"},
      {"OutOfRange_nominal_trolley_mass_kg", R"({ "nominal": { "trolley_mass_kg": 0 } })",
       ":/nominal/trolley_mass_kg: must be > 0, got 0"},
      {"OutOfRange_plant_payload_mass_kg_case2", R"({ "plant": { "payload_mass_kg": 2e6 } })",
       ":/plant/payload_mass_kg: must be <= 1e+06 (a heavy-lift container), got 2e+06"},
      {"OutOfRange_plant_swing_damping_Nmsprad",
       R"({ "plant": { "swing_damping_Nmsprad": -0.5 } })",
       ":/plant/swing_damping_Nmsprad: must be >= 0, got -0.5"},
      {"OutOfRange_initial_delta_rad", R"({ "initial": { "delta_rad": 2 } })",
       ":/initial/delta_rad: must be in [-1.45, 1.45], got 2"},
      {"OutOfRange_simulation_max_swing_rad", R"({ "simulation": { "max_swing_rad": 2 } })",
       ":/simulation/max_swing_rad: must be in [1e-06, 1.5], got 2"},
      {"OutOfRange_simulation_integrator_rk4_substeps",
       R"({ "simulation": { "integrator": { "rk4_substeps": 0 } } })",
       ":/simulation/integrator/rk4_substeps: must be in [1, 100000], got 0"},
      {"OutOfRange_simulation_integrator_relative_tolerance",
       R"({ "simulation": { "integrator": { "relative_tolerance": 1e-20 } } })",
       ":/simulation/integrator/relative_tolerance: must be >= 1e-15 (below double precision), got "
       "1e-20"},
      {"OutOfRange_reference_radius_m", R"({ "reference": { "radius_m": -0.1 } })",
       ":/reference/radius_m: must be >= 0, got -0.1"},
      {"OutOfRange_ship_roll_deg_harmonics_0_frequency_hz",
       R"({ "ship": { "model": "harmonics", "roll_deg": { "harmonics": [
              { "amplitude": 1, "frequency_hz": 2000 } ] } } })",
       ":/ship/roll_deg/harmonics/0/frequency_hz: must be <= 1000 Hz (the controller samples at 1 "
       "kHz), got 2000"},
      {"OutOfRange_ship_pitch_deg",
       R"({ "ship": { "model": "harmonics", "pitch_deg": { "offset": 70 } } })",
       ":/ship/pitch_deg: pitch amplitude must stay below 60 deg"},
      {"OutOfRange_disturbances_payload_pulses_0_start_s",
       R"({ "disturbances": { "payload_pulses": [
              { "start_s": -1, "duration_s": 0.1, "peak_N": [1, 2, 3] } ] } })",
       ":/disturbances/payload_pulses/0/start_s: must be >= 0, got -1"},
      {"OutOfRange_metrics_window_starts_s", R"({ "metrics": { "window_starts_s": [1, 2] } })",
       ":/metrics/window_starts_s: must start with 0"},
      {"OutOfRange_metrics_window_starts_s_case2",
       R"({ "metrics": { "window_starts_s": [0, 5, 5] } })",
       ":/metrics/window_starts_s: must be strictly increasing"},
      {"OutOfRange_metrics_window_starts_s_case3",
       R"({ "metrics": { "window_starts_s": [0, 100] } })",
       ":/metrics/window_starts_s: must lie inside the run (duration_s = 100)"},
      {"NonPhysical_plant_rope_length_m", R"({ "plant": { "rope_length_m": 0 } })",
       ":/plant/rope_length_m: must be > 0, got 0"},
      {"NonPhysical_simulation_sample_period_s", R"({ "simulation": { "sample_period_s": 0 } })",
       ":/simulation/sample_period_s: must be > 0, got 0"},
      {"NonPhysical_simulation_duration_s", R"({ "simulation": { "duration_s": -5 } })",
       ":/simulation/duration_s: must be > 0, got -5"},
      {"NonPhysical_simulation_sample_period_s_case2",
       R"({ "simulation": { "duration_s": 0.5, "sample_period_s": 1 } })",
       ":/simulation/sample_period_s: must not exceed duration_s (0.5 s), got 1"},
      {"NonPhysical_simulation_duration_s_case2",
       R"({ "simulation": { "duration_s": 1e6, "sample_period_s": 1e-6 } })",
       ":/simulation/duration_s: more than 1e8 samples (1e+06 s at 1e-06 s): refused"},
      {"NonPhysical_disturbances_payload_pulses_0_duration_s",
       R"({ "disturbances": { "payload_pulses": [
              { "start_s": 1, "duration_s": 0, "peak_N": [1, 2, 3] } ] } })",
       ":/disturbances/payload_pulses/0/duration_s: must be > 0, got 0"},
      {"MalformedJsonGivesLineAndColumn_root", "{\n  \"plant\": { \"payload_mass_kg\": 1.0, }\n}\n",
       ":/: malformed JSON at line 2, column 38: syntax error while parsing object key - "
       "unexpected '}'; expected string literal"},
      {"MalformedJsonGivesLineAndColumn_root_case2",
       "{\n  \"plant\": {\n    \"payload_mass_kg\": 1.0 // comment\n  }\n}\n",
       ":/: malformed JSON at line 3, column 28: syntax error while parsing object - invalid "
       "literal; last read: '1.0 /'; expected '}'"},
      {"MalformedJsonGivesLineAndColumn_a", "{ \"a\": 1, \"a\": 2 }",
       ":/a: duplicate key 'a' at line 1, column 11"},
      {"MalformedJsonGivesLineAndColumn_root_case3", "[]", ":/: expected an object, got array"},
      {"UnknownControllerName_controllers", R"({ "controllers": ["proposed-asmc", "pid"] })",
       ":/controllers: unknown controller 'pid'" + kKnownControllers},
      {"UnknownControllerName_controllers_case2", R"({ "controllers": [] })",
       ":/controllers: must name at least one controller"},
      {"UnknownControllerName_controllers_1", R"({ "controllers": ["passive", 3] })",
       ":/controllers/1: expected a string, got number"},
      {"NumbersBeyondADoubleNegativeZeroAndNanLiterals_simulation_duration_s",
       R"({ "simulation": { "duration_s": 1e999 } })",
       ":/simulation/duration_s: number out of range at line 1, column 37: number overflow parsing "
       "'1e999'"},
      {"NumbersBeyondADoubleNegativeZeroAndNanLiterals_plant_payload_mass_kg",
       R"({ "plant": { "payload_mass_kg": -0.0 } })",
       ":/plant/payload_mass_kg: must be > 0, got -0"},
      {"NumbersBeyondADoubleNegativeZeroAndNanLiterals_root",
       R"({ "plant": { "payload_mass_kg": NaN } })",
       ":/: malformed JSON at line 1, column 33: syntax error while parsing value - invalid "
       "literal; last read: '\"payload_mass_kg\": N'"},
      {"NumbersBeyondADoubleNegativeZeroAndNanLiterals_simulation_duration_s_case2",
       "{}",
       "--set:/simulation/duration_s: expected a number, got string",
       Loads::kScenario,
       {"/plant=null", "/simulation={}", "/simulation/duration_s=NaN"}},
      {"NumbersBeyondADoubleNegativeZeroAndNanLiterals_controllers",
       "{}",
       "--set:/controllers: in the value: number out of range at line 1, column 5: number overflow "
       "parsing '1e999'",
       Loads::kScenario,
       {"/controllers=1e999"}},
      {"NumbersBeyondADoubleNegativeZeroAndNanLiterals_simulation_integrator_rk4_substeps",
       R"({ "simulation": { "integrator": { "rk4_substeps": 1e300 } } })",
       ":/simulation/integrator/rk4_substeps: expected an integer in [-2147483648, 2147483647], "
       "got 1e+300"},
      {"BadGainsNameThePointer_lambda1_0", R"({ "extends": "paper", "lambda1": [-1, 150] })",
       ":/lambda1/0: must be > 0, got -1", Loads::kGainSet},
      {"BadGainsNameThePointer_lambda1_1", R"({ "lambda1": [220, 0] })",
       ":/lambda1/1: must be > 0, got 0", Loads::kGainSet},
      // Condition (14): λ3i/λ2i > 0.
      {"BadGainsNameThePointer_lambda3_0", R"({ "extends": "paper", "lambda3": [-21, -16] })",
       ":/lambda3/0: must have the sign of lambda2/0 (condition (14)), got -21", Loads::kGainSet},
      {"BadGainsNameThePointer_lambda3_1", R"({ "extends": "paper", "lambda3": [21, 16] })",
       ":/lambda3/1: must have the sign of lambda2/1 (condition (14)), got 16", Loads::kGainSet},
      {"BadGainsNameThePointer_accepted", R"({ "lambda2": [0, -1e-4], "lambda3": [-5, -16] })",
       kNoError, Loads::kGainSet},
      {"BadGainsNameThePointer_k_smc_N_1", R"({ "k_smc_N": [80, -1] })",
       ":/k_smc_N/1: must be >= 0, got -1", Loads::kGainSet},
      {"BadGainsNameThePointer_boundary_layer_0", R"({ "boundary_layer": [0, 0.5] })",
       ":/boundary_layer/0: must be > 0, got 0", Loads::kGainSet},
      {"BadGainsNameThePointer_alpha", R"({ "alpha": 0 })", ":/alpha: must be > 0, got 0",
       Loads::kGainSet},
      {"BadGainsNameThePointer_kappa_0", R"({ "kappa": [-4, 1.5] })",
       ":/kappa/0: must be >= 0, got -4", Loads::kGainSet},
      {"BadGainsNameThePointer_force_limit_N", R"({ "force_limit_N": 0 })",
       ":/force_limit_N: must be > 0 (inf = no limit), got 0", Loads::kGainSet},
      {"BadGainsNameThePointer_exp_sigma_cap", R"({ "exp_sigma_cap": -1 })",
       ":/exp_sigma_cap: must be > 0 (inf = no cap), got -1", Loads::kGainSet},
      {"BadGainsNameThePointer_k_star_initial_N", R"({ "k_star_min_N": 1 })",
       ":/k_star_initial_N: must be >= k_star_min_N (1), got 0.1", Loads::kGainSet},
      {"BadGainsNameThePointer_delay_samples", R"({ "delay_samples": 20000 })",
       ":/delay_samples: must be in [0, 10000], got 20000", Loads::kGainSet},
      {"BadGainsNameThePointer_delay_samples_case2", R"({ "delay_samples": 1.5 })",
       ":/delay_samples: expected an integer, got 1.5", Loads::kGainSet},
      {"BadGainsNameThePointer_lamda1", R"({ "lamda1": [1, 1] })",
       ":/lamda1: unknown key 'lamda1' (did you mean 'lambda1'?)", Loads::kGainSet},
      {"BadGainsNameThePointer_anti_windup", R"({ "anti_windup": "yes" })",
       ":/anti_windup: expected a boolean, got string", Loads::kGainSet},
      {"SetOverrideErrors_plnt_payload_mass_kg",
       "",
       "--set:/plnt/payload_mass_kg: '/plnt' does not exist in '@c1@' (did you mean '/plant'?)",
       Loads::kShippedC1,
       {"/plnt/payload_mass_kg=1"}},
      {"SetOverrideErrors_disturbances_payload_pulses_0_start_s",
       "",
       "--set:/disturbances/payload_pulses/0/start_s: '/disturbances' does not exist in '@c1@'",
       Loads::kShippedC1,
       {"/disturbances/payload_pulses/0/start_s=1"}},
      {"SetOverrideErrors_plant_payload_mass_kg",
       "",
       "--set:plant/payload_mass_kg: a JSON pointer must start with '/'",
       Loads::kShippedC1,
       {"plant/payload_mass_kg=1"}},
      {"SetOverrideErrors_root",
       "",
       "--set:/: expected /json/pointer=value, got '/plant/payload_mass_kg'",
       Loads::kShippedC1,
       {"/plant/payload_mass_kg"}},
      {"SetOverrideErrors_controllers_7",
       "",
       "--set:/controllers/7: index 7 is out of range for '/controllers' in '@c1@' (size 3)",
       Loads::kShippedC1,
       {"/controllers/7=passive"}},
      // The value is checked like any other, and the message names --set as its source.
      {"SetOverrideErrors_simulation_sample_period_s",
       "",
       "--set:/simulation/sample_period_s: must be > 0, got 0",
       Loads::kShippedC1,
       {"/simulation/sample_period_s=0"}},
      {"SetOverrideErrors_plant_payload_mas_kg",
       "",
       "--set:/plant/payload_mas_kg: unknown key 'payload_mas_kg' (did you mean "
       "'payload_mass_kg'?)",
       Loads::kShippedC1,
       {"/plant/payload_mas_kg=1"}},
      {"SetOverrideErrors_simulation_duration_s",
       "",
       "--set:/simulation/duration_s: expected a number, got string",
       Loads::kShippedC1,
       {"/simulation/duration_s=long"}},
      // Below the smallest double: refused as written, not read as 0 ("must be > 0, got 0").
      {"SetOverrideErrors_underflow",
       "",
       "--set:/plant/payload_mass_kg: in the value: number 1e-400 underflows: it is below the "
       "smallest double (about 4.9e-324) and would be read as 0",
       Loads::kShippedC1,
       {"/plant/payload_mass_kg=1e-400"}},
      {"BadValuesNameThePointer_underflow", R"({ "plant": { "payload_mass_kg": 1e-400 } })",
       ":/plant/payload_mass_kg: number 1e-400 underflows: it is below the smallest double (about "
       "4.9e-324) and would be read as 0"},
      {"AKeyOfAnotherShipModelIsNamedAsSuch_ship_roll_deg",
       R"({ "ship": { "model": "still", "roll_deg": { "offset": 1 } } })",
       ":/ship/roll_deg: is a key of ship model 'harmonics', not of 'still' (a model set in a file "
       "drops the inherited keys of the previous one)"},
      {"AKeyOfAnotherShipModelIsNamedAsSuch_ship_table",
       R"({ "ship": { "model": "harmonics", "table": { "file": "x.csv" } } })",
       ":/ship/table: is a key of ship model 'table', not of 'harmonics' (a model set in a file "
       "drops the inherited keys of the previous one)"},
      {"AKeyOfAnotherShipModelIsNamedAsSuch_ship_roll", R"({ "ship": { "roll": {} } })",
       ":/ship/roll: is a key of ship model 'spectrum', not of 'still' (a model set in a file "
       "drops the inherited keys of the previous one)"},
  };
}

class ScenarioMessages : public ScenarioFiles, public ::testing::WithParamInterface<MessageCase> {};

TEST_P(ScenarioMessages, NameTheFilePointerAndReason) {
  const MessageCase& c = GetParam();
  std::string error, file;
  switch (c.loads) {
    case Loads::kScenario:
      error = ScenarioError(c.document, c.sets);
      file = Path("s.json");
      break;
    case Loads::kGainSet:
      error = GainError(c.document);
      file = Path("g.json");
      break;
    case Loads::kShippedC1:
      file = (ShippedDataDir() / "c1-waves.json").string();
      error = ErrorOf([&] { LoadScenario(file, c.sets); });
      break;
  }
  // "@c1@": the shipped c1-waves.json, the document a --set is applied to.
  std::string expected = c.expected;
  if (const std::size_t at = expected.find("@c1@"); at != std::string::npos) {
    expected.replace(at, 4, file);
  }
  EXPECT_EQ(error, expected.starts_with(':') ? file + expected : expected);
}

INSTANTIATE_TEST_SUITE_P(Table, ScenarioMessages, ::testing::ValuesIn(MessageCases()),
                         [](const ::testing::TestParamInfo<MessageCase>& param_info) {
                           return param_info.param.name;
                         });

TEST_F(ScenarioFiles, UnknownKeyWithSuggestion) {
  // An unknown key in an inherited section is named in the parent that holds it.
  const std::string parent = Write("parent.json", R"({ "reference": { "radius": 0.1 } })");
  EXPECT_EQ(ScenarioError(R"({ "extends": "parent.json" })"),
            parent + ":/reference/radius: unknown key 'radius' (did you mean 'radius_m'?)");
}

TEST_F(ScenarioFiles, MalformedJsonGivesLineAndColumn) {
  // A malformed parent is named itself.
  const std::string parent = Write("parent.json", "{ \"plant\": }");
  EXPECT_EQ(ScenarioError(R"({ "extends": "parent.json" })"),
            parent +
                ":/: malformed JSON at line 1, column 12: syntax error while parsing value - "
                "unexpected '}'; expected '[', '{', or a literal");
}

TEST_F(ScenarioFiles, UnknownGainSetName) {
  // From the command line (run --gains): no file holds the name.
  EXPECT_EQ(ErrorOf([] { (void)LoadGainSet("nope"); }),
            "<input>:/: unknown gain set 'nope'" + ShippedGainList());
  // From a scenario: the file and the pointer that hold it (the parent that set it, or --set).
  EXPECT_EQ(ScenarioError(R"({ "gains": "nope" })"),
            Path("s.json") + ":/gains: unknown gain set 'nope'" + ShippedGainList());
  const std::string parent = Write("parent.json", R"({ "gains": "paper-saturate" })");
  EXPECT_EQ(ScenarioError(R"({ "extends": "parent.json" })"),
            parent + ":/gains: unknown gain set 'paper-saturate'" + ShippedGainList());
  EXPECT_EQ(ScenarioError(R"({ "gains": "paper" })", {"/gains=nope"}),
            "--set:/gains: unknown gain set 'nope'" + ShippedGainList());
  // --gains replaces the scenario's name: it is not the scenario's fault, it is --gains'.
  const Scenario s = LoadScenario(Write("t.json", "{}"));
  EXPECT_EQ(ErrorOf([&] { (void)LoadGainSet(s, "nope"); }),
            "--gains:/: unknown gain set 'nope'" + ShippedGainList());
  // A path that does not exist: named where it is referenced.
  EXPECT_EQ(ScenarioError(R"({ "gains": "mine.json" })"),
            Path("s.json") + ":/gains: cannot open gain set '" + Path("mine.json") +
                "': No such file or directory");
}

// ---------------------------------------------------------------------------------------------
// Hostile values (issue 8): refused with the file, the pointer and the reason, in linear time

// "[0,0,...,0]" with n elements.
std::string Zeros(std::size_t n) {
  std::string text = "[0";
  text.reserve(2 * n + 1);
  for (std::size_t i = 1; i < n; ++i) text += ",0";
  return text + "]";
}

TEST_F(ScenarioFiles, HugeArraysWhereNumbersOrPairsAreExpected) {
  const std::string p = Path("s.json");
  const std::string million = Zeros(999'990);  // just under kMaxJsonValues with the objects
  EXPECT_EQ(ScenarioError(R"({ "plant": { "payload_mass_kg": )" + million + "} }"),
            p + ":/plant/payload_mass_kg: expected a number, got array");
  EXPECT_EQ(ScenarioError(R"({ "reference": { "center_m": )" + million + "} }"),
            p + ":/reference/center_m: expected an array of 2 numbers, got 999990 elements");
  EXPECT_EQ(ScenarioError(R"({ "simulation": { "duration_s": ")" + std::string(10 << 20, 'x') +
                          R"(" } })"),
            p + ":/simulation/duration_s: expected a number, got string");
  EXPECT_EQ(ScenarioError(R"({ "metrics": { "window_starts_s": )" + million + "} }"),
            p + ":/metrics/window_starts_s: must be strictly increasing");
  // Past a million values the parser stops: a 16 MiB file of "{}," is 4 million DOM objects.
  std::string objects = "[{}";
  for (int i = 1; i < 1'200'000; ++i) objects += ",{}";
  EXPECT_EQ(ScenarioError(R"({ "disturbances": { "payload_pulses": )" + objects + "] } }"),
            p + ":/disturbances/payload_pulses/999997: more than 1000000 JSON values in one "
                "document");
  // 10 001 harmonics: refused before a reader is made for each.
  std::string harmonics = R"({"amplitude": 0, "frequency_hz": 0})";
  for (int i = 0; i < 10'000; ++i) harmonics += R"(, {"amplitude": 0, "frequency_hz": 0})";
  EXPECT_EQ(ScenarioError(R"({ "ship": { "model": "harmonics", "heave_m": { "harmonics": [)" +
                          harmonics + "] } } }"),
            p + ":/ship/heave_m/harmonics: at most 10000 components, got 10001");
  // A 1 MB value quoted back is clipped.
  EXPECT_EQ(ScenarioError(R"({ "reference": { "kind": ")" + std::string(1 << 20, 'c') + R"(" } })"),
            p + ":/reference/kind: expected one of 'circle', 'constant', 'move', got '" +
                std::string(100, 'c') + "...' (1048576 bytes)");
}

TEST_F(ScenarioFiles, NumbersBeyondADoubleNegativeZeroAndNanLiterals) {
  EXPECT_EQ(
      LoadScenario(Write("z.json", R"({ "initial": { "delta_rad": -0 } })")).initial_state[kDelta],
      0.0);
}

// 100 000 levels in a scenario, a parent, a gain set and gain_overrides: refused by the parser,
// so no recursive walk (merge patch, strict key checks, extends) ever sees them.
TEST_F(ScenarioFiles, DeepNestingAnywhereIsRefusedBeforeAnyRecursion) {
  std::string deep;
  for (int i = 0; i < 100'000; ++i) deep += R"({"a":)";
  deep += "1" + std::string(100'000, '}');
  std::string at_limit;  // "/a/a/...": the 63 levels below the key that holds it
  for (int i = 0; i < 63; ++i) at_limit += "/a";
  const std::string p = Path("s.json");
  EXPECT_EQ(ScenarioError(R"({"plant": )" + deep + "}"),
            p + ":/plant" + at_limit + ": JSON nested deeper than 64 levels at line 1, column 326");
  const std::string parent = Write("parent.json", R"({"gain_overrides": )" + deep + "}");
  EXPECT_EQ(ScenarioError(R"({"extends": "parent.json"})"),
            parent + ":/gain_overrides" + at_limit +
                ": JSON nested deeper than 64 levels at line 1, column 335");
  const std::string gains = Write("g.json", R"({"kappa": )" + deep + "}");
  EXPECT_EQ(
      ScenarioError(R"({"gains": "g.json"})"),
      gains + ":/kappa" + at_limit + ": JSON nested deeper than 64 levels at line 1, column 326");
  EXPECT_EQ(ScenarioError("{}", {"/plant=" + deep}),
            "--set:/plant" + at_limit.substr(0, 2 * 63) +
                "/a: in the value: JSON nested deeper than 64 levels at line 1, column 321");
}

// ---------------------------------------------------------------------------------------------
// Gain sets

TEST_F(ScenarioFiles, GainSetByPathRelativeToTheScenario) {
  Write("gains/mine.json", R"({ "extends": "paper", "force_limit_N": 30, "anti_windup": true })");
  const Scenario s = LoadScenario(Write("s.json", R"({ "gains": "gains/mine.json" })"));
  const GainSet g = LoadGainSet(s.gains_ref, fs::path(s.file).parent_path(), s.gain_overrides);
  EXPECT_EQ(g.name, "mine");
  EXPECT_EQ(g.gains.force_limit_N, 30.0);
  EXPECT_TRUE(g.gains.anti_windup);
  EXPECT_EQ(g.gains.surface.lambda1, Vec2(220, 150));
}

TEST_F(ScenarioFiles, GainOverridesArePatchedOntoTheGainSet) {
  const Scenario s = LoadScenario(Write("s.json", R"({
    "gains": "paper-saturated",
    "gain_overrides": { "force_limit_N": 20, "kappa": [1, 2], "k_star_min_N": null }
  })"));
  const GainSet g = LoadGainSet(s);
  EXPECT_EQ(g.gains.force_limit_N, 20.0);
  EXPECT_EQ(g.gains.kappa, Vec2(1, 2));
  // RFC 7386: the null deletes paper-saturated's K* floor, so K* is unbounded again (the default).
  EXPECT_TRUE(s.gain_overrides.contains("k_star_min_N"));
  EXPECT_TRUE(s.gain_overrides["k_star_min_N"].is_null());
  EXPECT_TRUE(std::isinf(g.gains.k_star_min_N) && g.gains.k_star_min_N < 0);
  EXPECT_FALSE(g.resolved.contains("k_star_min_N"));
  EXPECT_EQ(g.resolved["force_limit_N"], 20);
  // The same through the three-argument form (run --gains with a scenario's overrides).
  const GainSet same = LoadGainSet(s.gains_ref, dir_, s.gain_overrides);
  EXPECT_EQ(same.resolved, g.resolved);
}

// The overrides of an extends chain are merge patches applied in turn (parents first, then the
// file, then --set), exactly as the chain applies to the rest of the scenario: a null deletes the
// key from the gain set as patched so far, so the gain takes its built-in default.
TEST_F(ScenarioFiles, NullInGainOverridesDeletesConsistentlyWithExtends) {
  Write("parent.json", R"({
    "gains": "paper-saturated",
    "gain_overrides": { "force_limit_N": 20, "alpha": 2 }
  })");
  const Scenario s = LoadScenario(Write("child.json", R"({
    "extends": "parent.json",
    "gain_overrides": { "force_limit_N": null, "k_star_min_N": null, "beta_N": 6 }
  })"));
  EXPECT_EQ(s.gain_overrides, json::parse(R"({"force_limit_N": null, "k_star_min_N": null,
                                               "alpha": 2, "beta_N": 6})"));
  const GainSet g = LoadGainSet(s);
  EXPECT_TRUE(std::isinf(g.gains.force_limit_N));  // neither the parent's 20 nor the set's 50
  EXPECT_TRUE(std::isinf(g.gains.k_star_min_N) && g.gains.k_star_min_N < 0);
  EXPECT_EQ(g.gains.alpha, 2.0);   // inherited override
  EXPECT_EQ(g.gains.beta_N, 6.0);  // the child's own
  EXPECT_EQ(g.gains.surface.lambda1, Vec2(220, 150));

  // A value over an inherited null sets it again; "gain_overrides": null drops every override.
  const Scenario again = LoadScenario(Write("again.json", R"({
    "extends": "child.json", "gain_overrides": { "force_limit_N": 30 } })"));
  EXPECT_EQ(LoadGainSet(again).gains.force_limit_N, 30.0);
  const Scenario plain =
      LoadScenario(Write("plain.json", R"({ "extends": "child.json", "gain_overrides": null })"));
  EXPECT_EQ(plain.gain_overrides, json::object());
  EXPECT_EQ(LoadGainSet(plain).resolved, LoadGainSet("paper-saturated").resolved);

  // --set is the last patch: a null deletes in the gain set, a value over a null sets it.
  const std::string parent = Path("parent.json");
  const Scenario set = LoadScenario(parent, {"/gain_overrides/k_star_min_N=null"});
  EXPECT_TRUE(set.gain_overrides["k_star_min_N"].is_null());
  EXPECT_TRUE(std::isinf(LoadGainSet(set).gains.k_star_min_N));
  const Scenario reset = LoadScenario(Path("child.json"), {"/gain_overrides/force_limit_N=40"});
  EXPECT_EQ(LoadGainSet(reset).gains.force_limit_N, 40.0);
  // Outside gain_overrides --set null still deletes the member.
  const Scenario dropped = LoadScenario(parent, {"/gain_overrides=null"});
  EXPECT_EQ(dropped.gain_overrides, json::object());
}

// Errors in an override are the scenario's: the file that set it and its /gain_overrides pointer.
TEST_F(ScenarioFiles, GainOverrideErrorsNameTheScenarioAndPointer) {
  const std::string p = Path("s.json");
  const std::string parent = Write("parent.json", R"({ "gain_overrides": { "alpha": -3 } })");
  struct Case {
    std::string scenario;
    std::vector<std::string> sets;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {R"({ "gain_overrides": { "lamda1": [1, 1] } })",
       {},
       p + ":/gain_overrides/lamda1: unknown key 'lamda1' (did you mean 'lambda1'?)"},
      {R"({ "gain_overrides": { "lambda1": [220, 0] } })",
       {},
       p + ":/gain_overrides/lambda1/1: must be > 0, got 0"},
      {R"({ "gain_overrides": { "anti_windup": 1 } })",
       {},
       p + ":/gain_overrides/anti_windup: expected a boolean, got number"},
      {R"({ "extends": "parent.json", "gain_overrides": { "beta_N": 1 } })",
       {},
       parent + ":/gain_overrides/alpha: must be > 0, got -3"},
      {R"({ "gain_overrides": {} })",
       {"/gain_overrides/alpha=-2"},
       "--set:/gain_overrides/alpha: must be > 0, got -2"},
      {R"({ "gain_overrides": { "kappa": [1, 2] } })",
       {"/gain_overrides/kappa/1=-1"},
       "--set:/gain_overrides/kappa/1: must be >= 0, got -1"},
  };
  for (const Case& c : cases) EXPECT_EQ(ScenarioError(c.scenario, c.sets), c.expected);
  // A value of the gain set itself stays the gain set's.
  const std::string gains = Write("g.json", R"({ "extends": "paper", "alpha": -1 })");
  EXPECT_EQ(ScenarioError(R"({ "gains": "g.json", "gain_overrides": { "beta_N": 1 } })"),
            gains + ":/alpha: must be > 0, got -1");
  // Without a scenario (the three-argument form) the override has no file.
  EXPECT_EQ(ErrorOf([] {
              (void)LoadGainSet("paper", {}, json{{"alpha", -3}});
            }),
            "<input>:/gain_overrides/alpha: must be > 0, got -3");
}

// "gains" is a path relative to the folder of the file that names it (scenarios/README.md).
TEST_F(ScenarioFiles, GainsPathIsRelativeToTheFileThatNamesIt) {
  Write("base/gains/mine.json", R"({ "extends": "paper", "force_limit_N": 33 })");
  Write("base/parent.json", R"({ "gains": "gains/mine.json" })");
  const Scenario s =
      LoadScenario(Write("sub/child.json", R"({ "extends": "../base/parent.json" })"));
  EXPECT_EQ(LoadGainSet(s).gains.force_limit_N, 33.0);
}

// ---------------------------------------------------------------------------------------------
// --set

TEST_F(ScenarioFiles, SetOverridesAreApplied) {
  const fs::path c4 = ShippedDataDir() / "c4-impact.json";
  const Scenario s = LoadScenario(
      c4, {"/plant/payload_mass_kg=2.0", "/simulation/duration_s=3",
           "/disturbances/payload_pulses/0/start_s=1", "/controllers/-=passive", "/gains=paper"});
  EXPECT_EQ(s.plant.payload_mass_kg, 2.0);
  EXPECT_EQ(s.simulation.duration_s, 3.0);
  EXPECT_EQ(s.disturbances.payload_pulses.at(0).start_s, 1.0);
  EXPECT_EQ(s.window_starts_s, (std::vector<double>{0.0, 1.0}));
  EXPECT_EQ(s.controllers.size(), 4u);
  EXPECT_EQ(s.controllers.back(), ControlLaw::kPassive);
  EXPECT_EQ(s.gains_ref, "paper");                         // not JSON: the plain string
  EXPECT_EQ(s.resolved["plant"]["payload_mass_kg"], 2.0);  // the attribute records the override

  // Applied in order; null deletes; a new member of an existing object.
  const Scenario t = LoadScenario(c4, {"/plant/payload_mass_kg=2.0", "/plant/payload_mass_kg=1.2",
                                       "/disturbances=null", "/plant/swing_damping_Nmsprad=0.01"});
  EXPECT_EQ(t.plant.payload_mass_kg, 1.2);
  EXPECT_TRUE(t.disturbances.payload_pulses.empty());
  EXPECT_EQ(t.window_starts_s, (std::vector<double>{0.0}));
  EXPECT_EQ(t.plant.swing_damping_Nmsprad, 0.01);
}

// ---------------------------------------------------------------------------------------------
// A file of another kind where a scenario or a gain set belongs: the message says which kind it is

const std::string kGainSetUse =
    "give it with --gains, or name it in a \"gains\" member; `validate` reads a file as a gain set "
    "when it sits in a folder named gains/";

TEST_F(ScenarioFiles, AFileOfAnotherKindIsNamedAsSuch) {
  // A gain set given as a scenario.
  EXPECT_EQ(ScenarioError(R"({ "lambda1": [1, 1], "force_limit_N": 50 })"),
            Path("s.json") +
                ":/force_limit_N: unknown key 'force_limit_N' (this looks like a "
                "gain set, not a scenario: " +
                kGainSetUse + ")");
  // A copy of a shipped gain set that extends another by name: named by kind, not only "unknown".
  EXPECT_EQ(ScenarioError(R"({ "extends": "paper-saturated", "lambda1": [1, 1] })"),
            Path("s.json") + ":/extends: unknown shipped scenario 'paper-saturated'" +
                ShippedScenarioList().substr(0, ShippedScenarioList().size() - 1) +
                "; 'paper-saturated' is a shipped gain set, not a scenario); " + Path("s.json") +
                " looks like a gain set, not a scenario: " + kGainSetUse);
  // A scenario extending a sweep file: the sweep's own key is named, and the sweep as a sweep.
  const std::string sweep = Write("sweep.json", R"({ "base": "c1-waves", "axes": [], "seed": 3 })");
  EXPECT_EQ(ScenarioError(R"({ "extends": "sweep.json", "plant": { "payload_mass_kg": 1 } })"),
            sweep +
                ":/axes: unknown key 'axes' (this looks like a sweep file, not a scenario: run "
                "it with `cranebench sweep`, or name it in a tune's {\"training\": {\"sweep\": "
                "...}})");
  // A tune file, and an old metrics.json (a folder of scenarios that once was an output).
  EXPECT_EQ(ScenarioError(R"({ "law": "ngo-hong-smc", "training": ["c1-waves"], "keys": {} })"),
            Path("s.json") +
                ":/keys: unknown key 'keys' (this looks like a tune file, not a "
                "scenario: run it with `cranebench tune`)");
  EXPECT_EQ(ScenarioError(R"({ "cranebench_version": "0.1.0", "runs": [] })"),
            Path("s.json") +
                ":/cranebench_version: unknown key 'cranebench_version' (this looks "
                "like a metrics file, not a scenario: an output of cranebench, not an "
                "input)");

  // A scenario given as a gain set (a tune's "gains", --gains): by path, extending a shipped
  // scenario by name, and by name.
  const std::string scenario = Write(
      "scenario.json", R"({ "controllers": ["passive"], "plant": { "payload_mass_kg": 1 } })");
  EXPECT_EQ(ErrorOf([&] { (void)LoadGainSet(scenario); }),
            scenario +
                ":/controllers: unknown key 'controllers' (this looks like a scenario, not "
                "a gain set: run it with `cranebench run`, or name it in a sweep's "
                "\"base\" or a tune's \"training\")");
  const std::string child = Write("child.json", R"({ "extends": "c1-waves" })");
  EXPECT_EQ(ErrorOf([&] { (void)LoadGainSet(child); }),
            child + ":/extends: unknown gain set 'c1-waves'" +
                ShippedGainList().substr(0, ShippedGainList().size() - 1) +
                "; 'c1-waves' is a shipped scenario, not a gain set)");
  EXPECT_EQ(ErrorOf([&] { (void)LoadGainSet("c1-waves"); }),
            "<input>:/: unknown gain set 'c1-waves'" +
                ShippedGainList().substr(0, ShippedGainList().size() - 1) +
                "; 'c1-waves' is a shipped scenario, not a gain set)");
  // A scenario's own gain_overrides are gain-set keys: an unknown one there is no hint.
  EXPECT_EQ(ScenarioError(R"({ "extends": "c1-waves", "gain_overrides": { "plant": 1 } })"),
            Path("s.json") + ":/gain_overrides/plant: unknown key 'plant'");
  // A scenario of few keys of its own is still one: the resolved document decides.
  EXPECT_EQ(ScenarioError(R"({ "extends": "c1-waves", "seed": 3 })"),
            Path("s.json") + ":/seed: unknown key 'seed'");
}

// --set on a document that lacks the parent names that document, and its kind when it is no
// scenario: it blamed --set alone ("'/simulation' does not exist").
TEST_F(ScenarioFiles, SetWithAMissingParentNamesTheFileAndItsKind) {
  EXPECT_EQ(
      ScenarioError("{}", {"/simulation/duration_s=5"}),
      "--set:/simulation/duration_s: '/simulation' does not exist in '" + Path("s.json") + "'");
  EXPECT_EQ(ScenarioError(R"({ "lambda1": [220, 150], "alpha": 3 })", {"/simulation/duration_s=5"}),
            "--set:/simulation/duration_s: '/simulation' does not exist in '" + Path("s.json") +
                "' (this looks like a gain set, not a scenario: " + kGainSetUse + ")");
  EXPECT_EQ(ScenarioError(R"({ "cranebench_version": "0.1.0", "runs": [] })",
                          {"/simulation/duration_s=5"}),
            "--set:/simulation/duration_s: '/simulation' does not exist in '" + Path("s.json") +
                "' (this looks like a metrics file, not a scenario: an output of cranebench, not "
                "an input)");
}

// The scenario name (the file name without .json) labels every run: /runs/<scenario>/<controller>
// in traces.h5, metrics.json. `validate` accepted "..json" (name '.') and a name that is not UTF-8,
// which `run` then failed on with an internal error; the loader refuses both for every command.
TEST_F(ScenarioFiles, AScenarioNameMustLabelRuns) {
  const std::string text = R"({ "extends": "c1-waves" })";
  for (const std::string name : {"..json", "...json"}) {
    const std::string path = Write(name, text);
    EXPECT_EQ(ErrorOf([&] { (void)LoadScenario(path); }),
              path + ":/: the scenario name '" + name.substr(0, name.size() - 5) +
                  "' (the file name without .json) cannot label runs (HDF5 groups "
                  "/runs/<scenario>): rename the file");
  }
  const std::string latin1 = Write("caf\xe9.json", text);
  EXPECT_EQ(ErrorOf([&] { (void)LoadScenario(latin1); }),
            latin1 +
                ":/: the scenario name (the file name without .json) is not valid UTF-8 (byte "
                "0xE9 at offset 3): rename the file");
  EXPECT_EQ(LoadScenario(Write(".json", text)).name, ".json");  // a dot file: its name is whole
  EXPECT_EQ(LoadScenario(Write("caf\xc3\xa9.json", text)).name, "caf\xc3\xa9");
}

// ---------------------------------------------------------------------------------------------
// Where a message points (formerly known bugs, fixed at their root)

// A Validate() failure of a parameter struct names the file that set the value (a parent, --set),
// like every other check; a default that fails names the loaded file.
TEST_F(ScenarioFiles, ValidateFailureNamesTheFileThatSetTheValue) {
  const std::string parent = Write("parent.json", R"({ "plant": { "rope_length_m": 0 } })");
  EXPECT_EQ(ScenarioError(R"({ "extends": "parent.json" })"),
            parent + ":/plant/rope_length_m: must be > 0, got 0");
  EXPECT_EQ(ErrorOf([&] {
              LoadScenario(ShippedDataDir() / "harsh.json", {"/plant/payload_mass_kg=-1"});
            }),
            "--set:/plant/payload_mass_kg: must be > 0, got -1");
  // An array element (ReferenceSettings, IntegratorSettings and gain sets go the same way).
  const std::string gains = Write("g.json", R"({ "extends": "paper", "lambda1": [220, -1] })");
  EXPECT_EQ(ScenarioError(R"({ "extends": "c1-waves", "gains": "g.json" })"),
            gains + ":/lambda1/1: must be > 0, got -1");
  const std::string child = Write("child.json", R"({ "extends": "g.json" })");
  EXPECT_EQ(ErrorOf([&] { (void)LoadGainSet(child); }), gains + ":/lambda1/1: must be > 0, got -1");
  // The default k_star_initial_N 0.1 fails against a floor of 1: the loaded file is named.
  const std::string floor = Write("floor.json", R"({ "k_star_min_N": 1 })");
  const std::string top = Write("top.json", R"({ "extends": "floor.json" })");
  EXPECT_EQ(ErrorOf([&] { (void)LoadGainSet(top); }),
            top + ":/k_star_initial_N: must be >= k_star_min_N (1), got 0.1");
}

TEST_F(ScenarioFiles, GainOverrideErrorsNameTheScenario) {
  EXPECT_EQ(ScenarioError(R"({ "gains": "paper", "gain_overrides": {"alpha": -3} })"),
            Path("s.json") + ":/gain_overrides/alpha: must be > 0, got -3");
}

TEST_F(ScenarioFiles, UnknownGainSetNamesTheScenario) {
  EXPECT_EQ(ScenarioError(R"({ "gains": "nope" })"),
            Path("s.json") + ":/gains: unknown gain set 'nope'" + ShippedGainList());
}

// A file that sets another ship model replaces the inherited ship section: the keys of the
// previous model are dropped (scenarios/README.md, "ship").
TEST_F(ScenarioFiles, ChangingTheShipModelDropsTheInheritedModelKeys) {
  const Scenario still = LoadScenario(
      Write("still.json", R"({ "extends": "c1-waves", "ship": { "model": "still" } })"));
  EXPECT_TRUE(still.ship.still());
  EXPECT_EQ(still.resolved["ship"], json::parse(R"({"model": "still"})"));

  const Scenario spectrum = LoadScenario(Write("spectrum.json", R"({
    "extends": "c1-waves",
    "ship": { "model": "spectrum", "roll": { "natural_period_s": 8, "damping_ratio": 0.1,
                                             "gain_deg_per_m": 2 } }
  })"));
  EXPECT_FALSE(spectrum.ship.still());
  EXPECT_FALSE(spectrum.resolved["ship"].contains("roll_deg"));
  EXPECT_EQ(spectrum.ship.pitch().harmonics.size(), 0u);  // c1's pitch harmonics are gone

  // The same model again merges as any object does.
  const Scenario same = LoadScenario(Write("same.json", R"({
    "extends": "c1-waves", "ship": { "model": "harmonics", "heave_m": { "offset": 0.1 } } })"));
  EXPECT_EQ(same.ship.roll().harmonics.size(), 2u);
  EXPECT_EQ(same.ship.heave().offset, 0.1);

  // A parent without a model (a fragment) is merged, not replaced.
  Write("fragment.json", R"({ "ship": { "heave_m": { "offset": 0.2 } } })");
  const Scenario fragment = LoadScenario(Write("fragment-user.json", R"({
    "extends": "fragment.json", "ship": { "model": "harmonics" } })"));
  EXPECT_EQ(fragment.ship.heave().offset, 0.2);

  // --set follows the same rule.
  const Scenario set = LoadScenario(ShippedDataDir() / "c1-waves.json", {"/ship/model=still"});
  EXPECT_TRUE(set.ship.still());
  const Scenario unchanged =
      LoadScenario(ShippedDataDir() / "c1-waves.json", {"/ship/model=harmonics"});
  EXPECT_EQ(unchanged.ship.roll().harmonics.size(), 2u);
}

// A key of another model in the file (or --set) that chose the model is an error saying so.
TEST_F(ScenarioFiles, AKeyOfAnotherShipModelIsNamedAsSuch) {
  EXPECT_EQ(ErrorOf([] {
              (void)LoadScenario(ShippedDataDir() / "c1-waves.json",
                                 {"/ship/model=still", R"(/ship/pitch_deg={"offset": 1})"});
            }),
            "--set:/ship/pitch_deg: is a key of ship model 'harmonics', not of 'still' (a model "
            "set in a file drops the inherited keys of the previous one)");
}

}  // namespace
}  // namespace cranebench
