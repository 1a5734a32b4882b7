// Laws loaded from libraries (controllers/plugin_law.hpp, include/cranebench/law.h) as the harness
// runs them: the loader's refusals and where it looks, the gain-set section read with the strict
// reader's messages, the C twin of the Ngo–Hong SMC (examples/laws/ngo_hong_smc.c) equal to the
// built-in law bit for bit on every shipped scenario, the law's failures and crashes as failed
// runs (isolated by default), and the traced signals in traces.h5.
//
// Every library is copied into a scratch folder first: the loader refuses a library that others
// than its owner can write, or that lies in such a folder, and the build tree's folders are
// whatever the checkout's umask made them. A law stays loaded for the process and its name may be
// loaded from one file only, so the example laws are copied once per process (Libraries()).
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "controllers/plugin_law.hpp"
#include "core/error.hpp"
#include "core/format.hpp"
#include "harness/batch/batch.hpp"
#include "scenarios/reader/scenario.hpp"
#include "scenarios/reader/shipped_data.hpp"
#include "scenarios/reader/tune_file.hpp"
#include "sim/run_recorder.hpp"
#include "support/batch_runs.hpp"
#include "support/errors.hpp"
#include "support/sanitizers.hpp"
#include "support/scratch_dir.hpp"

namespace cranebench {
namespace {

namespace fs = std::filesystem;
using test_support::ErrorOf;
using test_support::ScratchDir;

// `library` copied to `dir`/`name` (default: its own file name), mode 0755.
std::string Install(const ScratchDir& dir, const fs::path& library, std::string name = "") {
  if (name.empty()) name = library.filename().string();
  const fs::path to = dir.path() / name;
  fs::create_directories(to.parent_path());
  fs::copy_file(library, to, fs::copy_options::overwrite_existing);
  fs::permissions(to, fs::perms(0755));
  return to.string();
}

fs::path BadLaw(const std::string& variant) {
  return fs::path(CRANEBENCH_BAD_LAW_DIR) / ("bad-law-" + variant + ".so");
}

// The example laws' copies of this process: pd-swing.so, ngo-hong-smc-c.so, broken.so.
const ScratchDir& Libraries() {
  static const ScratchDir dir;  // removed at exit
  static const bool installed = [] {
    for (const char* law :
         {CRANEBENCH_LAW_PD_SWING, CRANEBENCH_LAW_NGO_HONG_SMC_C, CRANEBENCH_LAW_BROKEN}) {
      Install(dir, law);
    }
    return true;
  }();
  (void)installed;
  return dir;
}
std::string Library(const std::string& name) {
  return Libraries().Path(name + ".so");
}

std::string LoadError(const std::string& path) {
  ControlLaw law;
  std::string reason;
  EXPECT_FALSE(ResolveControlLaw(path, {}, &law, &reason)) << path;
  return reason;
}

bool SameBits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

TEST(PluginLaws, TheLoaderRefusesWhatItCannotTrust) {
  ScratchDir dir;
  const std::string abi = Install(dir, BadLaw("abi"));
  EXPECT_EQ(LoadError(abi), "law library '" + abi +
                                "' refused: built for ABI version 2, this cranebench has 1 "
                                "(rebuild it against this version's cranebench/law.h)");
  const std::string size = Install(dir, BadLaw("size"));
  EXPECT_EQ(LoadError(size), "law library '" + size +
                                 "' refused: built with sizeof(cranebench_measurement) = 136, "
                                 "this cranebench has 144 (rebuild it against this version's "
                                 "cranebench/law.h)");
  const std::string builtin = Install(dir, BadLaw("builtin-name"));
  EXPECT_EQ(LoadError(builtin), "law library '" + builtin +
                                    "' refused: is named 'ngo-hong-smc', the name of a built-in "
                                    "law");
  const std::string upper = Install(dir, BadLaw("upper-name"));
  EXPECT_EQ(LoadError(upper), "law library '" + upper +
                                  "' refused: name 'Bad-Law' has a character outside [a-z0-9-]");
  const std::string bad_default = Install(dir, BadLaw("default"));
  EXPECT_EQ(LoadError(bad_default), "law library '" + bad_default +
                                        "' refused: field 1 (other_N): default must be >= 0, got "
                                        "-1");
  const std::string twice = Install(dir, BadLaw("twice"));
  EXPECT_EQ(LoadError(twice),
            "law library '" + twice + "' refused: field 1 (gain_N): key listed twice");
  const std::string no_entry = Install(dir, BadLaw("no-entry"));
  EXPECT_EQ(LoadError(no_entry), "law library '" + no_entry +
                                     "' refused: exports no function cranebench_law_v1 (is it a "
                                     "cranebench law?)");
  EXPECT_EQ(LoadError(dir.Path("missing.so")),
            "law library '" + dir.Path("missing.so") + "': No such file or directory");
}

TEST(PluginLaws, OnlyALibraryItsOwnerAloneCanReplaceIsLoaded) {
  ScratchDir dir;
  const std::string file = Install(dir, BadLaw("ok"), "writable/bad-law-ok.so");
  fs::permissions(file, fs::perms(0775));
  EXPECT_EQ(LoadError(file), "law library '" + file + "' refused: '" + file +
                                 "' can be written by others than its owner (mode 0775): "
                                 "cranebench loads only laws that their owner alone can replace "
                                 "(chmod go-w)");
  fs::permissions(file, fs::perms(0755));
  // The folder counts too (someone who can write it can replace the file)...
  const std::string folder = dir.Path("writable");
  fs::permissions(folder, fs::perms(0777));
  EXPECT_EQ(LoadError(file), "law library '" + file + "' refused: '" + folder +
                                 "' can be written by others than its owner (mode 0777): "
                                 "cranebench loads only laws that their owner alone can replace "
                                 "(chmod go-w)");
  // ... but not with the sticky bit, which keeps others from replacing what they do not own.
  fs::permissions(folder, fs::perms(01777));
  EXPECT_EQ(UnsafeLibraryReason(file), "");
  fs::permissions(folder, fs::perms(0755));
  if (::geteuid() == 0) {
    // A file of another user (not root) is refused even when only that user can write it.
    ASSERT_EQ(::chown(file.c_str(), 4321, 4321), 0);
    EXPECT_EQ(UnsafeLibraryReason(file),
              "'" + file +
                  "' belongs to uid 4321, neither you nor root: cranebench loads only "
                  "laws that you or root alone can replace");
    ASSERT_EQ(::chown(file.c_str(), 0, 0), 0);
  }
  ControlLaw law;
  std::string reason;
  ASSERT_TRUE(ResolveControlLaw(file, {}, &law, &reason)) << reason;
  EXPECT_EQ(LawOf(law).name, "bad-law-ok");
  EXPECT_FALSE(law.built_in());
  // Loading it again gives the same law; the same name from another file is refused.
  ControlLaw again;
  ASSERT_TRUE(ResolveControlLaw(file, {}, &again, &reason)) << reason;
  EXPECT_EQ(again, law);
  const std::string copy = Install(dir, BadLaw("ok"), "other/bad-law-ok.so");
  EXPECT_EQ(LoadError(copy), "law library '" + copy +
                                 "' refused: is named 'bad-law-ok', a law already loaded from " +
                                 fs::canonical(file).string());
}

TEST(PluginLaws, ANameIsLookedUpOnTheLawPathThenItMustBeTheLawsName) {
  ScratchDir dir;
  fs::create_directories(dir.path() / "second");
  fs::create_symlink(Library("pd-swing"), dir.path() / "second" / "renamed.so");
  const std::string path =
      dir.Path("nothing") + ":" + Libraries().string() + ":" + dir.Path("second");
  ASSERT_EQ(::setenv("CRANEBENCH_LAW_PATH", path.c_str(), 1), 0);
  ControlLaw law;
  std::string reason;
  EXPECT_EQ(LookUpControlLaw("pd-swing", {}, &law, &reason), LawLookup::kFound) << reason;
  EXPECT_EQ(LawOf(law).name, "pd-swing");
  EXPECT_EQ(LawOf(law).plugin->path, fs::canonical(Library("pd-swing")));
  EXPECT_EQ(LookUpControlLaw("renamed", {}, &law, &reason), LawLookup::kRefused);
  EXPECT_EQ(reason, "law library '" + dir.Path("second/renamed.so") +
                        "' is named 'pd-swing', not 'renamed' (an installed law's file is "
                        "<name>.so)");
  EXPECT_EQ(LookUpControlLaw("pid", {}, &law, &reason), LawLookup::kUnknown);
  const std::vector<fs::path> search = LawSearchPath();
  ASSERT_GE(search.size(), 3u);
  EXPECT_EQ(search[0], dir.Path("nothing"));
  ::unsetenv("CRANEBENCH_LAW_PATH");
}

// A gain set with pd-swing's section, in `dir`.
class PluginGains : public ::testing::Test {
 protected:
  void SetUp() override {
    library_ = Library("pd-swing");
    std::string reason;
    ASSERT_TRUE(ResolveControlLaw(library_, {}, &law_, &reason)) << reason;
  }
  ScratchDir dir_;
  std::string library_;
  ControlLaw law_;
};

TEST_F(PluginGains, TheSectionIsReadThroughTheLawsFieldsWithTheReadersMessages) {
  const std::string parent = dir_.Write("parent.json", R"({"extends": "paper",
    "pd-swing": {"kp_N_per_m": [12, 14], "kd_Ns_pr_m": 3}})");
  // A null deletes an inherited value; a key of no field is refused even so (a typo stays seen).
  const std::string clean = dir_.Write("clean.json", R"({"extends": "paper",
    "pd-swing": {"kp_N_per_m": [12, 14], "kd_Ns_per_m": [3, 3]}})");
  const std::string child = dir_.Write("child.json", R"({"extends": "clean.json",
    "pd-swing": {"kd_Ns_per_m": [-1, 2]}})");
  EXPECT_EQ(ErrorOf([&] { LoadGainSet(parent); }),
            parent +
                ":/pd-swing/kd_Ns_pr_m: unknown key 'kd_Ns_pr_m' (did you mean "
                "'kd_Ns_per_m'?)");
  EXPECT_EQ(ErrorOf([&] { LoadGainSet(child); }),
            child + ":/pd-swing/kd_Ns_per_m/0: must be >= 0, got -1");
  const std::string good = dir_.Write("good.json", R"({"extends": "clean.json",
    "pd-swing": {"kd_Ns_per_m": [5, 6], "ks_Ns_per_rad": null}})");
  const GainSet gs = LoadGainSet(good);
  const std::vector<double> gains = gs.LawGainsOf(law_);
  const PluginLaw& plugin = *LawOf(law_).plugin;
  ASSERT_EQ(gains.size(), plugin.default_gains.size());
  EXPECT_EQ(gains[0], 12.0);  // kp from clean.json
  EXPECT_EQ(gains[1], 14.0);
  EXPECT_EQ(gains[2], 5.0);  // kd from the child
  EXPECT_EQ(gains[3], 6.0);
  for (std::size_t k = 4; k < gains.size(); ++k) EXPECT_EQ(gains[k], plugin.default_gains[k]);
  // Without a section: the declared defaults.
  EXPECT_EQ(LoadGainSet("paper").LawGainsOf(law_), plugin.default_gains);
  // A section under a name that is no law is an unknown key, as any other.
  const std::string typo = dir_.Write("typo.json", R"({"pd-swong": {"kp_N_per_m": [1, 1]}})");
  EXPECT_EQ(
      ErrorOf([&] { LoadGainSet(typo); }).rfind(typo + ":/pd-swong: unknown key 'pd-swong'", 0), 0u)
      << ErrorOf([&] { LoadGainSet(typo); });
}

TEST_F(PluginGains, ARefusedInitIsAFailedRunWithTheLawsMessage) {
  // pd-swing refuses a proportional gain without damping (examples/laws/pd_swing.cpp).
  const std::string gains = dir_.Write("g.json", R"({"extends": "paper-saturated",
    "pd-swing": {"kd_Ns_per_m": [0, 10]}})");
  const Scenario sc =
      test_support::ShippedAs("c3-initial-swing", "short", {"/simulation/duration_s=0.5"});
  const GainSet gs = LoadGainSet(gains);
  const Plant plant(sc.plant, sc.ship, sc.disturbances);
  const RunOutcome outcome = RunClosedLoop(MakeProblem(sc, plant, law_, gs), nullptr);
  EXPECT_EQ(outcome.status, RunStatus::kFailed);
  EXPECT_EQ(outcome.failure_time_s, 0.0);
  EXPECT_EQ(outcome.samples, 0);
  EXPECT_EQ(outcome.reason.rfind("law 'pd-swing' refused to start (init): ", 0), 0u)
      << outcome.reason;
}

// Every sample of a run: the state, the commands and the law's signals.
class Samples : public SampleSink {
 public:
  void OnSample(const SampleRecord& r) override {
    records.push_back(r);
    signals.emplace_back(r.law_signals.begin(), r.law_signals.end());
  }
  std::vector<SampleRecord> records;
  std::vector<std::vector<double>> signals;
};

// The C twin (examples/laws/ngo_hong_smc.c) against the built-in Ngo–Hong SMC, on every shipped
// scenario with its own gain set (the twin's section holding the same gains): the same states,
// commands, applied forces and sliding signals at every sample, and the same metrics, bit for bit.
TEST(PluginLaws, TheCTwinOfTheNgoHongSmcEqualsTheBuiltInLawBitForBit) {
  ScratchDir dir;
  ControlLaw twin;
  std::string reason;
  ASSERT_TRUE(ResolveControlLaw(Library("ngo-hong-smc-c"), {}, &twin, &reason)) << reason;
  for (const std::string& name : ShippedScenarioNames()) {
    SCOPED_TRACE(name);
    const Scenario sc = LoadScenario(ShippedDataDir() / (name + ".json"));
    GainSet gs = LoadGainSet(sc);
    const ControllerGains& g = gs.gains;
    gs.law_gains["ngo-hong-smc-c"] = {
        g.surface.lambda1[0], g.surface.lambda1[1], g.surface.lambda2[0], g.surface.lambda2[1],
        g.surface.lambda3[0], g.surface.lambda3[1], g.k_smc_N[0],         g.k_smc_N[1],
        g.boundary_layer[0],  g.boundary_layer[1]};
    ASSERT_TRUE(g.include_reference_acceleration);  // what the twin always does
    const Plant plant(sc.plant, sc.ship, sc.disturbances);
    Samples built_in, c;
    RunRecorder built_in_metrics(0, RunSamples(sc), false), c_metrics(0, RunSamples(sc), false);
    const RunOutcome a =
        RunClosedLoop(MakeProblem(sc, plant, ControlLaw::kNgoHongSmc, gs), &built_in);
    const RunOutcome b = RunClosedLoop(MakeProblem(sc, plant, twin, gs), &c);
    ASSERT_EQ(a.status, b.status) << a.reason << " / " << b.reason;
    ASSERT_EQ(built_in.records.size(), c.records.size());
    ASSERT_GT(c.records.size(), 1000u);
    std::size_t differing = 0;
    for (std::size_t k = 0; k < c.records.size(); ++k) {
      const SampleRecord& x = built_in.records[k];
      const SampleRecord& y = c.records[k];
      const std::vector<double>& s = c.signals[k];
      ASSERT_EQ(s.size(), 8u);  // sigma, u_eq, u_sw, psi
      bool same = true;
      for (int i = 0; i < 4; ++i)
        same = same && SameBits(x.q[i], y.q[i]) && SameBits(x.qd[i], y.qd[i]);
      for (int i = 0; i < 2; ++i) {
        same = same && SameBits(x.control.u_cmd[i], y.control.u_cmd[i]) &&
               SameBits(x.u_applied[i], y.u_applied[i]) && SameBits(x.control.sigma[i], s[i]) &&
               SameBits(x.control.u_eq[i], s[2 + i]) && SameBits(x.control.u_sw[i], s[4 + i]) &&
               SameBits(x.control.psi[i], s[6 + i]);
      }
      if (!same && differing++ == 0) ADD_FAILURE() << "first difference at t = " << x.t;
      built_in_metrics.OnSample(x);
      c_metrics.OnSample(y);
    }
    EXPECT_EQ(differing, 0u);
    const double end = sc.simulation.duration_s;
    const RunMetrics ma = built_in_metrics.ComputeMetrics(sc.window_starts_s, end);
    const RunMetrics mb = c_metrics.ComputeMetrics(sc.window_starts_s, end);
    const std::vector<NamedMetric> la = ListMetrics(ma), lb = ListMetrics(mb);
    ASSERT_EQ(la.size(), lb.size());
    for (std::size_t i = 0; i < la.size(); ++i) {
      EXPECT_EQ(la[i].name, lb[i].name);
      EXPECT_TRUE(la[i].value.has_value() == lb[i].value.has_value() &&
                  (!la[i].value || SameBits(*la[i].value, *lb[i].value)))
          << la[i].name;
    }
  }
}

// broken.so's failures through a batch: a NaN force and an error status fail their run in
// process; a segfault, an abort and an endless loop (with --run-timeout) fail theirs in the worker
// process a loaded law runs in by default. The other runs are committed as without the failure.
TEST(PluginLaws, ABrokenLawFailsItsRunAndTheBatchGoesOn) {
  SKIP_FORKING_TEST_UNDER_ASAN();
  ScratchDir dir;
  const std::string library = Library("broken");
  ControlLaw broken;
  std::string reason;
  ASSERT_TRUE(ResolveControlLaw(library, {}, &broken, &reason)) << reason;
  struct Case {
    int mode;
    std::string reason_starts;
  };
  const std::vector<Case> cases = {
      {1, "control force non-finite"},
      {5, "law 'broken' failed: "},
      {2, "worker process killed by signal 11 (SIGSEGV)"},
      {3, "worker process killed by signal 6 (SIGABRT)"},
      {4, "run timed out after 1 s"},
  };
  std::vector<Scenario> scenarios;
  for (const Case& c : cases) {
    const std::string gains = dir.Write("g" + std::to_string(c.mode) + ".json",
                                        R"({"extends": "paper-saturated", "broken": {"mode": )" +
                                            std::to_string(c.mode) + R"(, "at_s": 0.2}})");
    scenarios.push_back(test_support::ShippedAs("c1-waves", "mode" + std::to_string(c.mode),
                                                {"/simulation/duration_s=0.5", "/gains=" + gains}));
  }
  BatchSettings settings;
  settings.controllers = {broken, ControlLaw::kPassive};
  settings.out_dir = dir.path() / "out";
  settings.run_timeout_s = 1.0;
  settings.jobs = 2;
  const BatchResult result = RunBatch(scenarios, settings);
  ASSERT_TRUE(result.committed);
  ASSERT_EQ(result.runs.size(), 2 * cases.size());
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const RunSummary& failed = result.runs[2 * i];
    const RunSummary& passive = result.runs[2 * i + 1];
    EXPECT_EQ(failed.controller, "broken");
    EXPECT_EQ(failed.outcome.status, RunStatus::kFailed) << cases[i].mode;
    EXPECT_EQ(failed.outcome.reason.rfind(cases[i].reason_starts, 0), 0u)
        << cases[i].mode << ": " << failed.outcome.reason;
    // The time of the last sample the law finished: a crash inside the step at 0.2 s is reported
    // at the sample before it (what the worker could still record).
    EXPECT_GE(failed.outcome.failure_time_s, 0.199) << failed.outcome.reason;
    EXPECT_LE(failed.outcome.failure_time_s, 0.2) << failed.outcome.reason;
    EXPECT_EQ(passive.outcome.status, RunStatus::kOk) << passive.outcome.reason;
  }
}

// pd-swing's traced signal lands in law_signals/<name> with its unit, and an isolated batch (the
// default for a loaded law) writes the same bits as one in process, whatever --jobs is.
TEST(PluginLaws, SignalsAreTracedAndIsolationChangesNoBit) {
  SKIP_FORKING_TEST_UNDER_ASAN();
  ScratchDir dir;
  ControlLaw pd;
  std::string reason;
  ASSERT_TRUE(ResolveControlLaw(Library("pd-swing"), {}, &pd, &reason)) << reason;
  const std::vector<Scenario> scenarios = {
      test_support::ShippedAs("c3-initial-swing", "a", {"/simulation/duration_s=1"}),
      test_support::ShippedAs("harsh", "b", {"/simulation/duration_s=1"})};
  std::vector<std::string> csv;
  for (const bool in_process : {false, true}) {
    for (const unsigned jobs : {1u, 2u}) {
      BatchSettings settings;
      settings.controllers = {pd};
      settings.in_process = in_process;
      settings.jobs = jobs;
      settings.trace_every = 1;
      settings.out_dir = dir.path() / ("out" + std::to_string(in_process) + std::to_string(jobs));
      const BatchResult result = RunBatch(scenarios, settings);
      ASSERT_TRUE(result.all_ok());
      std::ifstream in(result.metrics_csv);
      csv.emplace_back(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
      const auto traces = test_support::ReadRunTraces(result.traces_file, "/runs/b/pd-swing");
      EXPECT_EQ(traces.size(), TraceDatasets().size());
      for (const PluginSignal& signal : LawOf(pd).plugin->signals) {
        const auto values = test_support::ReadDataset(
            result.traces_file, "/runs/b/pd-swing/law_signals/" + std::string(signal.name));
        EXPECT_EQ(values.size(), traces.front().size() * signal.columns.size()) << signal.name;
        EXPECT_EQ(test_support::ReadStringAttribute(
                      result.traces_file,
                      "/runs/b/pd-swing/law_signals/" + std::string(signal.name), "units"),
                  signal.unit);
      }
    }
  }
  for (const std::string& text : csv) EXPECT_EQ(text, csv.front());
  // The signal datasets: the law's names, units and columns.
  const std::vector<TraceDatasetSpec>& specs = TraceDatasetsOf(pd);
  ASSERT_GT(specs.size(), TraceDatasets().size());
  const PluginLaw& law = *LawOf(pd).plugin;
  for (std::size_t i = 0; i < law.signals.size(); ++i) {
    const TraceDatasetSpec& spec = specs[TraceDatasets().size() + i];
    EXPECT_TRUE(spec.law_signal);
    EXPECT_EQ(spec.name, law.signals[i].name);
    EXPECT_EQ(spec.units, law.signals[i].unit);
  }
}

}  // namespace
}  // namespace cranebench

namespace cranebench {
namespace {

// A tune of a loaded law searches its tunable fields, writes them in the law's section, and
// refuses a field the law declares not tunable.
TEST(PluginLaws, ATuneSearchesTheLawsTunableFieldsInItsSection) {
  ScratchDir dir;
  const std::string library = Library("pd-swing");
  const std::string tune = dir.Write("t.json", R"({"law": ")" + library + R"(",
    "training": ["c3-initial-swing"], "set": ["/simulation/duration_s=1"],
    "keys": {"kd_Ns_per_m": {"min": 1, "max": 40, "axes": "tied"},
             "ks_Ns_per_rad": {"min": 0.5, "max": 20, "axes": "x"}},
    "budget": {"evaluations": 5}, "search": {"global": {"evaluations": 2}}})");
  const TuneDefinition t = LoadTune(tune);
  EXPECT_EQ(ControlLawName(t.law), "pd-swing");
  ASSERT_EQ(t.parameters.size(), 2u);
  EXPECT_EQ(t.parameters[0].section, "pd-swing");
  const nlohmann::json patch = TuneGainPatch(t, {7.0, 3.0});
  const PluginLaw& law = *LawOf(t.law).plugin;
  std::size_t ks_slot = 0;
  for (const PluginField& f : law.fields) {
    if (f.spec.key == "ks_Ns_per_rad") ks_slot = f.slot;
  }
  EXPECT_EQ(patch, nlohmann::json::parse(R"({"pd-swing": {"kd_Ns_per_m": [7, 7],
            "ks_Ns_per_rad": [3, )" + FormatNumber(law.default_gains[ks_slot + 1]) +
                                         "]}}"));
  EXPECT_EQ(t.resolved.at("law_library"), fs::canonical(library).string());

  const std::string fixed = dir.Write("f.json", R"({"law": ")" + library + R"(",
    "training": ["c3-initial-swing"], "keys": {"feedforward": {"min": 0, "max": 1}}})");
  EXPECT_EQ(ErrorOf([&] { LoadTune(fixed); }),
            fixed +
                ":/keys/feedforward: 'feedforward' is declared not tunable by the law: not a "
                "gain to tune (set it in the starting gain set)");
  const std::string broken = dir.Write("b.json", R"({"law": ")" + Library("broken") + R"(",
    "training": ["c3-initial-swing"], "keys": {"mode": {"min": 0, "max": 5}}})");
  EXPECT_EQ(ErrorOf([&] { LoadTune(broken); }),
            broken + ":/law: the law declares no tunable gain field");
  const std::string unknown = dir.Write("u.json", R"({"law": ")" + library + R"(",
    "training": ["c3-initial-swing"], "keys": {"k_smc_N": {"min": 1, "max": 5}}})");
  EXPECT_EQ(ErrorOf([&] {
              LoadTune(unknown);
            }).rfind(unknown + ":/keys/k_smc_N: unknown gain-set key 'k_smc_N'", 0),
            0u)
      << ErrorOf([&] { LoadTune(unknown); });
}

}  // namespace
}  // namespace cranebench
