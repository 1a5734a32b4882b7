// The laws shipped with cranebench as law libraries (laws/: lqr, shaped-pd) as the harness sees
// them: found by name in the build tree's laws folder, run in process by default (they are the
// project's code) while any other loaded law is isolated, and started once before the runs so that
// gains their init refuses are bad input naming the file, the pointer of the key and the law's
// reason, with nothing run and nothing written.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "controllers/plugin_law.hpp"
#include "core/error.hpp"
#include "harness/batch/batch.hpp"
#include "harness/batch/runner.hpp"
#include "scenarios/reader/scenario.hpp"
#include "scenarios/reader/shipped_data.hpp"
#include "scenarios/reader/sweep_file.hpp"
#include "support/batch_runs.hpp"
#include "support/errors.hpp"
#include "support/scratch_dir.hpp"

namespace cranebench {
namespace {

namespace fs = std::filesystem;
using test_support::ErrorOf;
using test_support::ScratchDir;

ControlLaw Shipped(const std::string& name) {
  ControlLaw law;
  std::string reason;
  EXPECT_TRUE(ResolveControlLaw(name, {}, &law, &reason)) << reason;
  return law;
}

TEST(ShippedLaws, AreFoundByNameInTheBuildTreeAndRunInProcess) {
  for (const std::string_view name : ShippedLawNames()) {
    const ControlLaw law = Shipped(std::string(name));
    const LawSpec& spec = LawOf(law);
    ASSERT_NE(spec.plugin, nullptr) << name;
    EXPECT_EQ(spec.name, name);
    EXPECT_TRUE(spec.plugin->shipped) << spec.plugin->path;
    EXPECT_EQ(spec.plugin->path.filename(), std::string(name) + ".so");
    EXPECT_EQ(spec.plugin->path.parent_path().filename(), "laws");
    EXPECT_FALSE(spec.isolated_by_default);
    RunnerSettings settings;
    EXPECT_FALSE(settings.Isolates(law)) << name;
    settings.isolate = true;
    EXPECT_TRUE(settings.Isolates(law)) << name;
    settings.isolate = false;
    settings.run_timeout_s = 5;
    EXPECT_TRUE(settings.Isolates(law)) << name;
  }
}

TEST(ShippedLaws, AnyOtherLoadedLawIsIsolatedByDefault) {
  // pd-swing (examples/laws) by path, from a folder only its owner can write.
  const ScratchDir dir;
  const fs::path to = dir.path() / "pd-swing.so";
  fs::copy_file(CRANEBENCH_LAW_PD_SWING, to, fs::copy_options::overwrite_existing);
  fs::permissions(to, fs::perms(0755));
  ControlLaw law;
  std::string reason;
  // It may be loaded already (by another test of this binary), from another scratch copy.
  if (!ResolveControlLaw(to.string(), {}, &law, &reason)) {
    ASSERT_TRUE(ParseControlLaw("pd-swing", &law)) << reason;
  }
  ASSERT_NE(LawOf(law).plugin, nullptr);
  EXPECT_FALSE(LawOf(law).plugin->shipped);
  EXPECT_TRUE(LawOf(law).isolated_by_default);
  RunnerSettings settings;
  EXPECT_TRUE(settings.Isolates(law));
  settings.in_process = true;
  EXPECT_FALSE(settings.Isolates(law));
}

class ShippedLawStarts : public ::testing::Test {
 protected:
  void SetUp() override { law_ = Shipped("shaped-pd"); }
  ScratchDir dir_;
  ControlLaw law_;
};

TEST_F(ShippedLawStarts, GainsTheInitRefusesAreBadInputAtTheKeyTheLawNames) {
  const Scenario sc =
      test_support::ShippedAs("c3-initial-swing", "short", {"/simulation/duration_s=0.5"});
  const std::string prefix =
      ": law 'shaped-pd' refuses these gains for scenario 'short' (its nominal crane, T_s = "
      "0.001 s): ";
  // A per-axis key's axis (shaped-pd refuses kd = 0 where kp > 0).
  const std::string axis = dir_.Write("axis.json", R"({"extends": "retuned",
    "shaped-pd": {"kd_Ns_per_m": [80, 0]}})");
  const std::string axis_error = ErrorOf([&] { CheckLawStarts(sc, LoadGainSet(axis), law_); });
  EXPECT_EQ(axis_error.rfind(axis + ":/shaped-pd/kd_Ns_per_m/1" + prefix + "kd_Ns_per_m/1: ", 0),
            0u)
      << axis_error;
  // A scalar key (the shaper must be a whole number).
  const std::string scalar = dir_.Write("scalar.json", R"({"extends": "retuned",
    "shaped-pd": {"shaper": 1.5}})");
  const std::string scalar_error = ErrorOf([&] { CheckLawStarts(sc, LoadGainSet(scalar), law_); });
  EXPECT_EQ(scalar_error.rfind(scalar + ":/shaped-pd/shaper" + prefix + "shaper: ", 0), 0u)
      << scalar_error;
  // Set by --set: located there.
  const Scenario set = test_support::ShippedAs(
      "c3-initial-swing", "short",
      {"/simulation/duration_s=0.5", R"(/gain_overrides/shaped-pd={"shaper": 2.5})"});
  const std::string set_error = ErrorOf([&] { CheckLawStarts(set, LoadGainSet(set), law_); });
  EXPECT_EQ(set_error.rfind("--set:/gain_overrides/shaped-pd/shaper" + prefix + "shaper: ", 0), 0u)
      << set_error;
  // Accepted gains: no error. A built-in law has no init to try.
  EXPECT_EQ(ErrorOf([&] { CheckLawStarts(sc, LoadGainSet("retuned"), law_); }),
            test_support::kNoError);
  EXPECT_EQ(ErrorOf([&] { CheckLawStarts(sc, LoadGainSet(axis), ControlLaw::kNgoHongSmc); }),
            test_support::kNoError);
}

TEST(ShippedLaws, LqrWeightsWithoutAStabilisingSolutionAreRefusedAtTheirKey) {
  // No weight on y's trolley position and no integral action: the position mode (an integrator at
  // z = 1) is not detectable, so the Riccati equation has no stabilising solution (laws/lqr).
  const ScratchDir dir;
  const std::string gains = dir.Write("lqr.json", R"({"extends": "retuned",
    "lqr": {"q_position_per_m2": [100, 0]}})");
  const Scenario sc = test_support::ShippedAs("c1-waves", "short", {"/simulation/duration_s=0.5"});
  const std::string error =
      ErrorOf([&] { CheckLawStarts(sc, LoadGainSet(gains), Shipped("lqr")); });
  EXPECT_EQ(error.rfind(gains + ":/lqr/q_position_per_m2/1: law 'lqr' refuses these gains for "
                                "scenario 'short' (its nominal crane, T_s = 0.001 s): "
                                "q_position_per_m2/1: ",
                        0),
            0u)
      << error;
  EXPECT_NE(error.find("no stabilising LQR gain exists"), std::string::npos) << error;
  // With integral action the integral sees the position: a stabilising solution exists.
  const std::string integral = dir.Write("integral.json", R"({"extends": "retuned",
    "lqr": {"q_position_per_m2": [100, 0], "q_integral_per_m2s2": [10, 10]}})");
  EXPECT_EQ(ErrorOf([&] { CheckLawStarts(sc, LoadGainSet(integral), Shipped("lqr")); }),
            test_support::kNoError);
}

TEST_F(ShippedLawStarts, ABatchOrSweepWithSuchGainsRunsNothingAndWritesNothing) {
  const std::string bad = dir_.Write("bad.json", R"({"extends": "retuned",
    "shaped-pd": {"shaper": 1.5}})");
  const Scenario sc =
      test_support::ShippedAs("c3-initial-swing", "short", {"/simulation/duration_s=0.5"});
  BatchSettings settings;
  settings.controllers = {ControlLaw::kNgoHongSmc, law_};
  settings.gains = bad;
  settings.jobs = 1;
  settings.out_dir = dir_.path() / "out";
  const std::string error = ErrorOf([&] { RunBatch({sc}, settings); });
  EXPECT_EQ(error.rfind(bad + ":/shaped-pd/shaper: law 'shaped-pd' refuses these gains", 0), 0u)
      << error;
  EXPECT_FALSE(fs::exists(settings.out_dir));

  // A sweep checks its bases' own values when it is read.
  const std::string base = (ShippedDataDir() / "c3-initial-swing.json").string();
  const std::string sweep = dir_.Write("sweep.json", R"({"base": ")" + base + R"(",
    "gains": "bad.json", "controllers": ["shaped-pd"], "set": ["/simulation/duration_s=0.5"],
    "axes": [{"name": "m", "pointer": "/plant/payload_mass_kg", "values": [0.5, 1.0]}]})");
  const std::string sweep_error = ErrorOf([&] { LoadSweep(sweep); });
  EXPECT_NE(sweep_error.find(":/shaped-pd/shaper: law 'shaped-pd' refuses these gains"),
            std::string::npos)
      << sweep_error;
}

}  // namespace
}  // namespace cranebench
