// Sweeps (harness/batch/sweep.hpp): the expansion of axes into points (random axes drawn per point;
// the draws themselves are tests/core/test_random.cpp's), every validation path by its full
// message, and the output directory contract — resume after deletion or cancellation writes the
// same bytes as an uninterrupted sweep, shards merge into the unsharded outputs. Runs are 1 s long:
// the tests check bookkeeping, not physics.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/metrics.hpp"
#include "harness/batch/sweep.hpp"
#include "support/errors.hpp"
#include "support/output_files.hpp"
#include "support/scratch_dir.hpp"

namespace cranebench {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using test_support::ErrorOf;
using test_support::ReadText;
using test_support::WithoutTiming;

TEST(SweepStatistics, PercentileInterpolatesBetweenOrderStatistics) {
  // NumPy: np.percentile([1, 2, 3, 4], [5, 50, 95, 100]) = 1.15, 2.5, 3.85, 4.
  const std::vector<double> v = {1, 2, 3, 4};
  EXPECT_DOUBLE_EQ(Percentile(v, 0.05), 1.15);
  EXPECT_DOUBLE_EQ(Percentile(v, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(Percentile(v, 0.95), 3.85);
  EXPECT_DOUBLE_EQ(Percentile(v, 1.0), 4.0);
  EXPECT_DOUBLE_EQ(Percentile({5.0}, 0.95), 5.0);
}

TEST(SweepShard, ParsesKOverNAndRejectsTheRest) {
  const Shard s = ParseShard("2/3");
  EXPECT_EQ(s.index, 2u);
  EXPECT_EQ(s.count, 3u);
  EXPECT_TRUE(s.Contains(5));
  EXPECT_FALSE(s.Contains(6));
  EXPECT_EQ(s.ToString(), "2/3");
  for (const char* bad : {"3/3", "1", "a/2", "1/0", "-1/2", "1/2x", "/2"}) {
    EXPECT_EQ(ErrorOf([&] { ParseShard(bad); }),
              std::string("--shard:/: expected K/N with 0 <= K < N (e.g. 0/4), got '") + bad + "'");
  }
}

TEST(SweepExamples, EveryShippedSweepLoadsWithItsPointCount) {
  const fs::path dir = fs::path(CRANEBENCH_SOURCE_DIR) / "scenarios" / "sweeps";
  const std::vector<std::pair<std::string, std::size_t>> expected = {
      {"payload-rope.json", 16},
      {"impact-force.json", 5},
      {"sea-state.json", 20},
      {"lambda.json", 9},
      {"mass-rope-monte-carlo.json", 24},
      {"fair-held-out-monte-carlo.json", 200}};
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir)) files += e.path().extension() == ".json";
  EXPECT_EQ(files, expected.size()) << "a sweep in " << dir << " is not listed here";
  for (const auto& [name, points] : expected) {
    SCOPED_TRACE(name);
    const SweepDefinition s = LoadSweep(dir / name);
    EXPECT_EQ(ExpandSweep(s).size(), points);
    EXPECT_FALSE(s.description.empty());
  }
}

class SweepFiles : public test_support::ScratchTest {
 protected:
  // A sweep file with the given axes (JSON text of the array) on c1-waves, 1 s runs.
  std::string WriteSweep(const std::string& name, const std::string& axes,
                         const std::string& extra = "") {
    return Write(name, R"({"description": "test", "base": "c1-waves",
      "set": ["/simulation/duration_s=1"], "controllers": ["proposed-asmc", "ngo-hong-smc"],
      "gains": "retuned",)" +
                           extra + R"( "axes": )" + axes + "}");
  }
};

TEST_F(SweepFiles, GridIsTheCartesianProductWithTheLastAxisFastest) {
  const std::string file = WriteSweep("grid.json", R"([
      {"name": "m", "pointer": "/plant/payload_mass_kg", "linspace": [0.5, 2.0, 2]},
      {"pointer": "/plant/rope_length_m", "values": [0.2, 0.3, 0.45]}])");
  const SweepDefinition s = LoadSweep(file);
  ASSERT_EQ(s.axes.size(), 2u);
  EXPECT_EQ(s.axes[1].name, "/plant/rope_length_m");  // the pointer labels an unnamed axis
  const std::vector<SweepPoint> points = ExpandSweep(s);
  ASSERT_EQ(points.size(), 6u);
  EXPECT_EQ(points[0].name, "p0000");
  EXPECT_EQ(points[5].name, "p0005");
  EXPECT_EQ(points[1].values, (std::vector<json>{0.5, 0.3}));
  EXPECT_EQ(points[3].values, (std::vector<json>{2.0, 0.2}));
  EXPECT_EQ(points[4].overrides,
            (std::vector<std::string>{"/simulation/integrator=" + SweepDefaultIntegrator().dump(),
                                      "/simulation/duration_s=1", "/plant/payload_mass_kg=2.0",
                                      "/plant/rope_length_m=0.3"}));
}

// A parent's relative paths (its bases, its gains) are the parent's, as its own extends are, even
// when the extending sweep's folder holds files of the same names.
TEST_F(SweepFiles, AParentsRelativePathsResolveFromTheParentsFolder) {
  for (const std::string folder : {"g1", "g2"}) {
    Write(folder + "/start.json", R"({"extends": "retuned"})");
    Write(folder + "/s.json", R"({"extends": "c1-waves", "controllers": ["ngo-hong-smc"]})");
  }
  Write("g1/parent.json", R"({"base": ["s.json", "c4-impact"], "gains": "start.json",
    "axes": [{"name": "m", "pointer": "/plant/payload_mass_kg", "values": [0.5, 1]}]})");
  const SweepDefinition s =
      LoadSweep(Write("g2/child.json", R"({"extends": "../g1/parent.json"})"));
  ASSERT_EQ(s.bases.size(), 2u);
  EXPECT_EQ(s.bases[0].path, (dir_ / "g1" / "s.json").string());
  EXPECT_EQ(s.gains, (dir_ / "g1" / "start.json").string());
  // What the child sets itself is the child's.
  const SweepDefinition own =
      LoadSweep(Write("g2/own.json", R"({"extends": "../g1/parent.json", "base": "s.json"})"));
  EXPECT_EQ(own.bases.at(0).path, (dir_ / "g2" / "s.json").string());
  EXPECT_EQ(own.gains, (dir_ / "g1" / "start.json").string());
}

TEST_F(SweepFiles, ATableRecordsBytesAreInTheBaseHash) {
  // The resolved scenario names the CSV record but does not contain it: editing the record must
  // change the plan, or a resume or merge would mix points of two seas.
  const fs::path record =
      fs::path(CRANEBENCH_SOURCE_DIR) / "scenarios" / "examples" / "ss3-record.csv";
  std::string csv = ReadText(record);
  Write("record.csv", csv);
  Write("table.json",
        R"({"extends": ")" +
            (fs::path(CRANEBENCH_SOURCE_DIR) / "scenarios" / "c1-waves.json").string() +
            R"(", "ship": {"model": "table", "table": {"file": "record.csv", "units": "deg"}}})");
  const std::string sweep = Write("s.json", R"({"base": "table.json",
      "set": ["/simulation/duration_s=1"],
      "axes": [{"name": "m", "pointer": "/plant/payload_mass_kg", "values": [0.5, 1.5]}]})");
  const std::string before = LoadSweep(sweep).bases.at(0).scenario_hash;
  EXPECT_EQ(LoadSweep(sweep).bases.at(0).scenario_hash, before);
  const std::size_t last_digit = csv.find_last_of("0123456789");
  ASSERT_NE(last_digit, std::string::npos);
  csv[last_digit] = csv[last_digit] == '1' ? '2' : '1';
  Write("record.csv", csv);
  EXPECT_NE(LoadSweep(sweep).bases.at(0).scenario_hash, before);
}

TEST_F(SweepFiles, PointsRunOnTheFastPathUnlessTheFileSaysOtherwise) {
  const std::string axes = R"("axes": [{"pointer": "/plant/payload_mass_kg", "values": [1]}])";
  const auto load = [&](const std::string& integrator) {
    return LoadSweep(Write("i.json", R"({"base": "c1-waves", )" + integrator + axes + "}"));
  };
  // Default: the fast path, first, so the file's `set` and the axes apply on top of it.
  SweepDefinition s = load("");
  ASSERT_FALSE(s.set.empty());
  EXPECT_EQ(s.set.front(), "/simulation/integrator=" + SweepDefaultIntegrator().dump());
  EXPECT_EQ(s.bases[0].resolved["simulation"]["integrator"], SweepDefaultIntegrator());
  EXPECT_NE(s.integrator_note.find("sweep default"), std::string::npos);
  // "scenario": each base's own (c1-waves: CVODE Adams).
  s = load(R"("integrator": "scenario", )");
  EXPECT_TRUE(s.set.empty());
  EXPECT_EQ(s.bases[0].resolved["simulation"]["integrator"]["method"], "adams");
  // An object replaces the base's integrator section.
  s = load(R"("integrator": {"method": "rk4", "rk4_substeps": 2}, )");
  EXPECT_EQ(s.bases[0].resolved["simulation"]["integrator"],
            json({{"method", "rk4"}, {"rk4_substeps", 2}}));
  // Errors name the sweep file and the pointer inside its integrator member.
  const std::string file =
      Write("i.json", R"({"base": "c1-waves", "integrator": "fast", )" + axes + "}");
  EXPECT_EQ(ErrorOf([&] { (void)LoadSweep(file); }),
            file + R"(:/integrator: expected "scenario" (each base's own integrator) or an )"
                   "integrator object, got 'fast'");
  Write("i.json", R"({"base": "c1-waves", "integrator": {"method": "euler"}, )" + axes + "}");
  EXPECT_EQ(ErrorOf([&] { (void)LoadSweep(file); }),
            file +
                ":/integrator/method: expected one of 'adams', 'bdf', 'rk4', 'erk', "
                "'arkode-erk', got 'euler' (base 'c1-waves')");
}

TEST_F(SweepFiles, LinspaceEndsExactlyAtStop) {
  const SweepDefinition s = LoadSweep(
      WriteSweep("l.json", R"([{"pointer": "/plant/rope_length_m", "linspace": [0.2, 0.5, 4]}])"));
  ASSERT_EQ(s.axes[0].values.size(), 4u);
  EXPECT_EQ(s.axes[0].values[0].get<double>(), 0.2);
  EXPECT_DOUBLE_EQ(s.axes[0].values[1].get<double>(), 0.3);
  EXPECT_EQ(s.axes[0].values[3].get<double>(), 0.5);
}

TEST_F(SweepFiles, ScaleMultipliesTheBaseValueAtEveryPointer) {
  const SweepDefinition s = LoadSweep(WriteSweep("s.json", R"([{"name": "k",
      "pointers": ["/ship/roll_deg/harmonics/0/amplitude", "/ship/pitch_deg/harmonics/1/amplitude"],
      "operation": "scale", "values": [0.5, 3]}])"));
  const std::vector<SweepPoint> points = ExpandSweep(s);
  ASSERT_EQ(points.size(), 2u);
  // c1-waves: roll harmonic 0 amplitude 2.0 deg, pitch harmonic 1 amplitude 0.4 deg.
  // overrides[0] is the sweep's integrator, [1] the file's `set`.
  EXPECT_EQ(points[1].overrides[2], "/ship/roll_deg/harmonics/0/amplitude=6.0");
  EXPECT_EQ(points[1].overrides[3],
            "/ship/pitch_deg/harmonics/1/amplitude=" + json(0.4 * 3).dump());
  EXPECT_EQ(points[1].values[0], json(3));
}

TEST_F(SweepFiles, RandomAxesDrawOncePerPointReproducibly) {
  const std::string file = WriteSweep("r.json", R"([
      {"name": "m", "pointer": "/plant/payload_mass_kg", "values": [0.5, 1.0, 1.5]},
      {"name": "l", "pointer": "/plant/rope_length_m",
       "random": {"distribution": "uniform", "low": 0.2, "high": 0.5, "samples": 4}}])",
                                      R"("seed": 42,)");
  const std::vector<SweepPoint> a = ExpandSweep(LoadSweep(file));
  const std::vector<SweepPoint> b = ExpandSweep(LoadSweep(file));
  ASSERT_EQ(a.size(), 12u);  // 3 grid values × 4 draws
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].values, b[i].values);
    EXPECT_EQ(a[i].values[0], json(0.5 * static_cast<double>(1 + i / 4)));
    std::mt19937_64 rng = StreamGenerator(42, i, 1);
    EXPECT_EQ(a[i].values[1].get<double>(), DrawUniform(rng, 0.2, 0.5));
  }
  EXPECT_NE(a[0].values[1], a[1].values[1]);
}

TEST_F(SweepFiles, ZipTakesTheIthValueOfEveryAxis) {
  const SweepDefinition s = LoadSweep(WriteSweep("z.json", R"([
      {"name": "m", "pointer": "/plant/payload_mass_kg", "values": [0.5, 1.0]},
      {"name": "l", "pointer": "/plant/rope_length_m", "linspace": [0.2, 0.4, 2]}])",
                                                 R"("mode": "zip",)"));
  const std::vector<SweepPoint> points = ExpandSweep(s);
  ASSERT_EQ(points.size(), 2u);
  EXPECT_EQ(points[1].values, (std::vector<json>{1.0, 0.4}));
}

TEST_F(SweepFiles, SeveralBasesAreTheOutermostDimension) {
  const SweepDefinition s = LoadSweep(Write("b.json", R"({"base": ["c1-waves", "c4-impact"],
      "axes": [{"pointer": "/plant/payload_mass_kg", "values": [0.5, 1.0, 1.5]}]})"));
  const std::vector<SweepPoint> points = ExpandSweep(s);
  ASSERT_EQ(points.size(), 6u);
  EXPECT_EQ(points[2].base, 0u);
  EXPECT_EQ(points[3].base, 1u);
  EXPECT_EQ(s.bases[1].name, "c4-impact");
  EXPECT_EQ(s.bases[1].controllers.size(), 3u);  // the scenario's own list
}

TEST_F(SweepFiles, EveryBadInputNamesFilePointerAndReason) {
  const std::string f = (dir_ / "bad.json").string();
  const auto error = [&](const std::string& axes, const std::string& extra = "") {
    WriteSweep("bad.json", axes, extra);
    return ErrorOf([&] { LoadSweep(f); });
  };
  EXPECT_EQ(error(R"([{"pointer": "plant/payload_mass_kg", "values": [1]}])"),
            f + ":/axes/0/pointer: 'plant/payload_mass_kg' is not a JSON pointer (RFC 6901, e.g. "
                "/plant/payload_mass_kg)");
  EXPECT_EQ(error(R"([{"pointer": "/plnt/payload_mass_kg", "values": [1]}])"),
            f + ":/axes/0/pointer: '/plnt' does not exist (did you mean '/plant'?) (in base "
                "'c1-waves')");
  EXPECT_EQ(error(R"([{"pointer": "/plant/payload_mass_kg", "values": [1, -1]}])"),
            f + ":/axes/0/values/1: /plant/payload_mass_kg: must be > 0, got -1 (value -1 on base "
                "'c1-waves')");
  EXPECT_EQ(error(R"([{"pointer": "/plant/payload_mass_kg", "values": []}])"),
            f + ":/axes/0/values: must not be empty");
  EXPECT_EQ(error(R"([{"pointer": "/plant/payload_mass_kg", "linspace": [1, 2, 2.5]}])"),
            f + ":/axes/0/linspace/2: the number of values must be an integer in [1, 1000000], "
                "got 2.5");
  EXPECT_EQ(
      error(R"([{"pointer": "/plant/payload_mass_kg", "values": [1], "linspace": [1, 2, 2]}])"),
      f + ":/axes/0/random: give exactly one of 'values', 'linspace' and 'random'");
  EXPECT_EQ(error(R"([{"pointer": "/plant/payload_mass_kg"}])"),
            f + ":/axes/0/values: missing required key 'values' (or 'linspace' or 'random')");
  EXPECT_EQ(error(R"([{"pointer": "/plant/payload_mass_kg", "random": {"distribution": "normal",
      "mean": 1, "std": 0, "samples": 3}}])"),
            f + ":/axes/0/random/std: must be > 0, got 0");
  EXPECT_EQ(error(R"([{"pointer": "/plant/payload_mass_kg", "random": {"distribution": "gauss",
      "mean": 1, "std": 1, "samples": 3}}])"),
            f + ":/axes/0/random/distribution: expected one of 'uniform', 'log-uniform', "
                "'normal', got 'gauss'");
  EXPECT_EQ(error(R"([{"pointer": "/plant/payload_mass_kg", "random": {"distribution": "uniform",
      "low": 2, "high": 1, "samples": 3}}])"),
            f + ":/axes/0/random/high: must be > low (2), got 1");
  EXPECT_EQ(error(R"([{"pointer": "/plant/payload_mass_kg", "random": {"distribution": "uniform",
      "low": 1, "high": 2, "samples": 3, "mean": 1}}])"),
            f + ":/axes/0/random/mean: unknown key 'mean'");
  EXPECT_EQ(error(R"([
      {"name": "a", "pointer": "/plant/payload_mass_kg", "random": {"distribution": "uniform",
       "low": 1, "high": 2, "samples": 3}},
      {"name": "b", "pointer": "/plant/rope_length_m", "random": {"distribution": "uniform",
       "low": 0.2, "high": 0.3, "samples": 4}}])"),
            f + ":/axes/1/random/samples: every random axis of a grid sweep draws once per point, "
                "so all give the same samples: axis 'a' gives 3, this one 4");
  EXPECT_EQ(error(R"([{"name": "a", "pointer": "/plant/payload_mass_kg", "values": [1, 2]},
                      {"name": "b", "pointer": "/plant/rope_length_m", "values": [0.3]}])",
                  R"("mode": "zip",)"),
            f + ":/axes/1: a zip sweep takes the i-th value of every axis, so all have the same "
                "length: axis 'a' has 2, this one 1");
  EXPECT_EQ(error(R"([{"name": "a", "pointer": "/plant/payload_mass_kg", "values": [1]},
                      {"name": "a", "pointer": "/plant/rope_length_m", "values": [0.3]}])"),
            f + ":/axes/1/name: axis name 'a' given twice (names label the outputs)");
  // An axis named like a column metrics.csv already has: the fixed ones (from where the CSV
  // defines them) and the metrics'.
  for (const auto& columns : {std::span<const std::string_view>(kMetricsCsvRunColumns),
                              std::span<const std::string_view>(kMetricsCsvPointColumns)}) {
    for (const std::string_view column : columns) {
      EXPECT_EQ(error(R"([{"name": ")" + std::string(column) +
                      R"(", "pointer": "/plant/payload_mass_kg", "values": [1]}])"),
                f + ":/axes/0/name: axis name '" + std::string(column) +
                    "' is a fixed column of metrics.csv: the axis columns follow it in "
                    "metrics.csv, so name the axis otherwise");
    }
  }
  for (const std::string metric : {"w0.start_s", "w1.t_red_0.02rad_s", "rms_ux_N", "max_k_N"}) {
    EXPECT_EQ(error(R"([{"name": ")" + metric +
                    R"(", "pointer": "/plant/payload_mass_kg", "values": [1]}])"),
              f + ":/axes/0/name: axis name '" + metric +
                  "' is the name of a metric (a column of metrics.csv): the axis columns follow "
                  "it in metrics.csv, so name the axis otherwise");
  }
  EXPECT_EQ(error(R"([{"name": "w01.start_s", "pointer": "/plant/payload_mass_kg",
                       "values": [1]}])"),
            test_support::kNoError);  // no window's prefix is "w01."
  // Two axes (or one axis twice) on one value.
  EXPECT_EQ(error(R"([{"name": "a", "pointer": "/plant/payload_mass_kg", "values": [1]},
                      {"name": "b", "pointer": "/plant/payload_mass_kg", "values": [2]}])"),
            f + ":/axes/1/pointer: '/plant/payload_mass_kg' is also set by axis 'a' (at "
                "/axes/0/pointer): a point would run one value and be labelled with both");
  EXPECT_EQ(error(R"([{"name": "a", "pointer": "/plant", "values": [{"payload_mass_kg": 1}]},
                      {"name": "b", "pointers": ["/plant/rope_length_m", "/plant/payload_mass_kg"],
                       "values": [2]}])"),
            f + ":/axes/1/pointers/0: '/plant/rope_length_m' overlaps '/plant', which is also set "
                "by axis 'a' (at /axes/0/pointer): a point would run one value and be labelled "
                "with both");
  EXPECT_EQ(error(R"([{"pointers": ["/plant/payload_mass_kg", "/plant/payload_mass_kg"],
                       "values": [1]}])"),
            f + ":/axes/0/pointers/1: '/plant/payload_mass_kg' is also set by this axis (at "
                "/axes/0/pointers/0): a point would run one value and be labelled with both");
  EXPECT_EQ(error(R"([{"name": "a", "pointer": "/plant/payload_mass", "values": [1]},
                      {"name": "b", "pointer": "/plant/payload_mass_kg", "values": [2]}])")
                .find("also set"),
            std::string::npos);  // a common prefix is not one pointer inside another
  EXPECT_EQ(error(R"([{"pointer": "/reference/kind", "operation": "scale", "values": [2]}])"),
            f + ":/axes/0/pointer: '/reference/kind' is a string in base 'c1-waves', a 'scale' "
                "axis multiplies a number");
  EXPECT_EQ(error(R"([{"pointer": "/ship/roll_deg/harmonics/5/amplitude", "operation": "scale",
                       "values": [2]}])"),
            f + ":/axes/0/pointer: '/ship/roll_deg/harmonics/5/amplitude' does not exist in base "
                "'c1-waves' (a 'scale' axis multiplies the base's value)");
  EXPECT_EQ(error(R"([{"pointer": "/plant/rope_length_m", "operation": "scale",
                       "values": ["x"]}])"),
            f + ":/axes/0/values/0: a 'scale' axis multiplies numbers: expected a number, got "
                "string");
  EXPECT_EQ(error(R"([{"pointer": "/gain_overrides/lambda1", "values": [[1, 1], [1, 2, 3]]}])")
                .rfind(f + ":/axes/0/values/1: ", 0),
            0u);
  EXPECT_EQ(error("[]", R"("sed": 3,)"), f + ":/sed: unknown key 'sed' (did you mean 'seed'?)");
  EXPECT_EQ(error("[]", R"("mode": "cartesian",)"),
            f + ":/mode: expected one of 'grid', 'zip', got 'cartesian'");

  Write("bad.json", R"({"base": "c9-nothing", "axes": []})");
  EXPECT_EQ(ErrorOf([&] { LoadSweep(f); })
                .rfind(f + ":/base: unknown shipped scenario 'c9-nothing' "
                           "(shipped: c1-waves, ",
                       0),
            0u);
  Write("bad.json", R"({"base": ["c1-waves", 3], "axes": []})");
  EXPECT_EQ(ErrorOf([&] { LoadSweep(f); }), f + ":/base/1: expected a string, got number");
  Write("bad.json", R"({"base": "missing.json", "axes": []})");
  EXPECT_EQ(ErrorOf([&] { LoadSweep(f); }),
            f + ":/base: cannot open '" + (dir_ / "missing.json").string() + "'");
  Write("bad.json", R"({"base": "c1-waves", "controllers": ["proposed-asmc", "pid"], "axes": []})");
  EXPECT_EQ(ErrorOf([&] { LoadSweep(f); }),
            f + ":/controllers/1: unknown controller 'pid' (known: proposed-asmc, "
                "zhu-khayati-asmc, ngo-hong-smc, passive); a law library is named by its path, or "
                "by <name> for <name>.so on CRANEBENCH_LAW_PATH or in the installed laws folder "
                "(`cranebench list` shows the folders)");
  Write("bad.json", R"({"base": "c1-waves", "set": ["/simulation/duration_s=1",
      "/plant/rope_length_m=0"], "axes": []})");
  EXPECT_EQ(ErrorOf([&] { LoadSweep(f); }),
            f + ":/set/1: /plant/rope_length_m: must be > 0, got 0 (base 'c1-waves')");
  Write("bad.json", R"({"axes": []})");
  EXPECT_EQ(ErrorOf([&] { LoadSweep(f); }), f + ":/: missing required key 'base'");
  // A malformed "set" entry is named at its own pointer, not at "/set" with an empty pointer.
  const std::string set_file = Write(
      "set.json", R"({"base": "c1-waves", "set": ["/simulation/duration_s=1", "/simulation"]})");
  EXPECT_EQ(ErrorOf([&] { LoadSweep(set_file); }),
            set_file + ":/set/1: expected /json/pointer=value, got '/simulation'");
}

TEST_F(SweepFiles, NonPhysicalRandomDrawIsNamedWithItsPoint) {
  // A normal draw far below zero: the point cannot be built, the sweep stops before any run.
  const std::string file = WriteSweep("neg.json", R"([{"name": "m",
      "pointer": "/plant/payload_mass_kg",
      "random": {"distribution": "normal", "mean": -5, "std": 0.1, "samples": 2}}])");
  const SweepDefinition s = LoadSweep(file);
  SweepSettings settings;
  settings.out_dir = dir_ / "out";
  const std::string e = ErrorOf([&] { RunSweep(s, settings); });
  EXPECT_EQ(e.rfind(file + ":/axes: point p0000 (base 'c1-waves', m = -", 0), 0u) << e;
  EXPECT_NE(e.find("): /plant/payload_mass_kg: must be > 0, got -"), std::string::npos) << e;
  EXPECT_FALSE(fs::exists(dir_ / "out" / "metrics.json"));
}

// The small sweep of the run tests: 2 × 2 grid, 2 controllers, 1 s runs.
class SweepRun : public SweepFiles {
 protected:
  void SetUp() override {
    SweepFiles::SetUp();
    file_ = WriteSweep("small.json", R"([
        {"name": "m", "pointer": "/plant/payload_mass_kg", "values": [0.5, 1.5]},
        {"name": "l", "pointer": "/plant/rope_length_m", "values": [0.25, 0.4]}])");
  }
  SweepResult Run(const fs::path& out, unsigned jobs = 2, Shard shard = {},
                  const std::atomic<bool>* cancel = nullptr,
                  const std::function<void(const SweepProgress&)>& progress = nullptr) {
    SweepSettings settings;
    settings.jobs = jobs;
    settings.out_dir = out;
    settings.shard = shard;
    settings.cancel = cancel;
    return RunSweep(LoadSweep(file_), settings, progress);
  }
  // metrics.json and aggregate.json without wall times, metrics.csv and sweep.json as bytes.
  static std::string Outputs(const fs::path& out) {
    return WithoutTiming(json::parse(ReadText(out / "metrics.json"))).dump(1) +
           ReadText(out / "aggregate.json") + ReadText(out / "metrics.csv") +
           ReadText(out / "sweep.json");
  }

  std::string file_;
};

TEST_F(SweepRun, WritesPointFilesMetricsAndAggregates) {
  const fs::path out = dir_ / "out";
  const SweepResult r = Run(out);
  EXPECT_FALSE(r.interrupted);
  EXPECT_EQ(r.points_run, 4u);
  EXPECT_EQ(r.runs_run, 8u);
  EXPECT_EQ(r.outputs.points_expected, 4u);
  EXPECT_TRUE(r.outputs.complete());
  for (const char* p : {"p0000", "p0001", "p0002", "p0003"}) {
    EXPECT_TRUE(fs::exists(out / "points" / (std::string(p) + ".json"))) << p;
  }
  EXPECT_FALSE(fs::exists(out / ".scratch"));

  const json metrics = json::parse(ReadText(out / "metrics.json"));
  ASSERT_EQ(metrics.at("runs").size(), 8u);
  const json& run3 = metrics.at("runs").at(3);  // point 1, second controller
  EXPECT_EQ(run3.at("scenario"), "c1-waves.p0001");
  EXPECT_EQ(run3.at("controller"), "ngo-hong-smc");
  EXPECT_EQ(run3.at("point"), 1);
  EXPECT_EQ(run3.at("point_name"), "p0001");
  EXPECT_EQ(run3.at("axis_values"), (json{{"m", 0.5}, {"l", 0.4}}));
  EXPECT_EQ(run3.at("status"), "ok");
  EXPECT_TRUE(metrics.at("sweep").at("complete").get<bool>());
  // The run entry is the point file's entry (MetricsJson's schema) plus the point's fields.
  json from_point = json::parse(ReadText(out / "points" / "p0001.json")).at("runs").at(1);
  json stripped = run3;
  for (const char* k : {"point", "point_name", "base", "axis_values"}) stripped.erase(k);
  EXPECT_EQ(stripped, from_point);

  const json agg = json::parse(ReadText(out / "aggregate.json"));
  // Groups: (all, m=0.5, m=1.5, l=0.25, l=0.4) × 2 controllers.
  ASSERT_EQ(agg.at("groups").size(), 10u);
  const json& all = agg.at("groups").at(0);
  EXPECT_EQ(all.at("controller"), "proposed-asmc");
  EXPECT_TRUE(all.at("axis").is_null());
  EXPECT_EQ(all.at("runs"), 4);
  EXPECT_EQ(all.at("failure_rate"), 0.0);
  const json& peak = all.at("metrics").at("w0.peak_swing_rad");
  EXPECT_EQ(peak.at("n"), 4);
  EXPECT_LE(peak.at("min").get<double>(), peak.at("p05").get<double>());
  EXPECT_LE(peak.at("p05").get<double>(), peak.at("p50").get<double>());
  EXPECT_LE(peak.at("p95").get<double>(), peak.at("max").get<double>());
  const json& by_mass = agg.at("groups").at(5);  // m = 1.5, ngo-hong-smc
  EXPECT_EQ(by_mass.at("axis"), "m");
  EXPECT_EQ(by_mass.at("value"), 1.5);
  EXPECT_EQ(by_mass.at("controller"), "ngo-hong-smc");
  EXPECT_EQ(by_mass.at("runs"), 2);

  const std::string csv = ReadText(out / "metrics.csv");
  EXPECT_NE(csv.find(",point,point_name,base,m,l\n"), std::string::npos);
  EXPECT_NE(csv.find(",1,p0001,c1-waves,0.5,0.4\n"), std::string::npos);
  EXPECT_NE(r.outputs.table.find("m=1.5"), std::string::npos) << r.outputs.table;
}

TEST_F(SweepRun, ResumeRunsOnlyTheMissingPointsAndWritesTheSameOutputs) {
  const fs::path out = dir_ / "out";
  Run(out);
  const std::string first = Outputs(out);
  fs::remove(out / "points" / "p0001.json");
  fs::remove(out / "points" / "p0003.json");
  const SweepResult again = Run(out, 1);
  EXPECT_EQ(again.points_resumed, 2u);
  EXPECT_EQ(again.points_run, 2u);
  EXPECT_EQ(Outputs(out), first);
  const SweepResult nothing = Run(out);
  EXPECT_EQ(nothing.points_run, 0u);
  EXPECT_EQ(Outputs(out), first);
}

TEST_F(SweepRun, CancelKeepsFinishedPointsAndResumeCompletes) {
  const fs::path out = dir_ / "out";
  std::atomic<bool> cancel{false};
  // One worker: the flag is raised when the first point is stored, so no other point starts.
  const SweepResult r = Run(out, 1, {}, &cancel, [&](const SweepProgress&) { cancel.store(true); });
  EXPECT_TRUE(r.interrupted);
  EXPECT_EQ(r.points_run, 1u);
  EXPECT_EQ(r.outputs.points_finished, 1u);
  EXPECT_FALSE(r.outputs.complete());
  EXPECT_TRUE(fs::exists(out / "points" / "p0000.json"));
  EXPECT_FALSE(fs::exists(out / "points" / "p0001.json"));
  const json metrics = json::parse(ReadText(out / "metrics.json"));
  EXPECT_FALSE(metrics.at("sweep").at("complete").get<bool>());
  EXPECT_EQ(metrics.at("runs").size(), 2u);

  const SweepResult resumed = Run(out);
  EXPECT_FALSE(resumed.interrupted);
  EXPECT_EQ(resumed.points_resumed, 1u);
  Run(dir_ / "fresh");
  EXPECT_EQ(Outputs(out), Outputs(dir_ / "fresh"));
}

TEST_F(SweepRun, CancelledBeforeTheStartRunsNothing) {
  std::atomic<bool> cancel{true};
  const SweepResult r = Run(dir_ / "out", 2, {}, &cancel);
  EXPECT_TRUE(r.interrupted);
  EXPECT_EQ(r.points_run, 0u);
  EXPECT_TRUE(fs::is_empty(dir_ / "out" / "points"));
}

TEST_F(SweepRun, ShardsMergeIntoTheUnshardedOutputs) {
  Run(dir_ / "all");
  const SweepResult s0 = Run(dir_ / "s0", 1, ParseShard("0/2"));
  const SweepResult s1 = Run(dir_ / "s1", 1, ParseShard("1/2"));
  EXPECT_EQ(s0.points_run, 2u);
  EXPECT_EQ(s1.outputs.points_expected, 2u);
  EXPECT_TRUE(fs::exists(dir_ / "s1" / "points" / "p0001.json"));
  EXPECT_FALSE(fs::exists(dir_ / "s1" / "points" / "p0000.json"));
  const SweepOutputs merged = MergeSweeps({dir_ / "s0", dir_ / "s1"}, dir_ / "merged");
  EXPECT_TRUE(merged.complete());
  EXPECT_EQ(Outputs(dir_ / "merged"), Outputs(dir_ / "all"));
  // Merging into one of the inputs works too.
  MergeSweeps({dir_ / "s0", dir_ / "s1"}, dir_ / "s0");
  EXPECT_EQ(Outputs(dir_ / "s0"), Outputs(dir_ / "all"));
}

TEST_F(SweepRun, MergeRefusesMissingPointsAndOtherSweeps) {
  Run(dir_ / "s0", 1, ParseShard("0/2"));
  EXPECT_EQ(ErrorOf([&] { MergeSweeps({dir_ / "s0"}, dir_ / "m"); }),
            (dir_ / "s0").string() +
                ":/: 2 of 4 points are missing from the inputs (p0001, p0003): run their shards, "
                "or merge with --allow-incomplete");
  const SweepOutputs partial = MergeSweeps({dir_ / "s0"}, dir_ / "m", true);
  EXPECT_FALSE(partial.complete());
  EXPECT_EQ(partial.points_finished, 2u);

  file_ = WriteSweep("other.json", R"([
        {"name": "m", "pointer": "/plant/payload_mass_kg", "values": [0.5, 1.6]},
        {"name": "l", "pointer": "/plant/rope_length_m", "values": [0.25, 0.4]}])");
  Run(dir_ / "s1", 1, ParseShard("1/2"));
  const std::string e = ErrorOf([&] { MergeSweeps({dir_ / "s0", dir_ / "s1"}, dir_ / "m2"); });
  EXPECT_EQ(e, (dir_ / "s1" / "sweep.json").string() +
                   ":/axes/0/values/1: a different sweep than '" + (dir_ / "s0").string() +
                   "' (it differs here): only shards of one sweep merge");
  fs::create_directories(dir_ / "junk");
  Write("junk/sweep.json", R"({"points": 3})");
  EXPECT_EQ(ErrorOf([&] { MergeSweeps({dir_ / "junk"}, dir_ / "m4"); })
                .rfind((dir_ / "junk" / "sweep.json").string() +
                           ":/: not a sweep plan written by cranebench: ",
                       0),
            0u);
  EXPECT_EQ(ErrorOf([&] { MergeSweeps({dir_ / "nothing"}, dir_ / "m3"); }),
            (dir_ / "nothing" / "sweep.json").string() +
                ":/: not a sweep output directory (no sweep.json; was it written by `cranebench "
                "sweep --out`?)");
}

TEST_F(SweepRun, MergeRefusesATamperedPlanBeforeUsingItsIndicesOrNames) {
  // merge reads sweep.json from the input directories: a point number beyond the plan would index
  // past its records, a name like '../x' would write outside --out, an unknown base would be a
  // lookup failure. Each is an input error naming the plan file and the pointer.
  Run(dir_ / "good");
  const json plan = json::parse(ReadText(dir_ / "good" / "sweep.json"));
  const std::string plan_file = (dir_ / "bad" / "sweep.json").string();
  const auto merge_with = [&](const std::string& pointer, const json& value) {
    json tampered = plan;
    tampered[json::json_pointer(pointer)] = value;
    fs::remove_all(dir_ / "bad");
    fs::create_directories(dir_ / "bad");
    Write("bad/sweep.json", tampered.dump(2));
    return ErrorOf([&] { MergeSweeps({dir_ / "bad"}, dir_ / "merged"); });
  };
  EXPECT_EQ(
      merge_with("/points/1/point", 99),
      plan_file + ":/points/1/point: not a sweep plan written by cranebench: expected 1, got 99");
  EXPECT_EQ(merge_with("/points/2/name", "../../x"),
            plan_file +
                ":/points/2/name: not a sweep plan written by cranebench: expected 'p0002', got "
                "'../../x'");
  EXPECT_EQ(merge_with("/points/2/name", "p0003"),
            plan_file +
                ":/points/2/name: not a sweep plan written by cranebench: expected 'p0002', got "
                "'p0003'");
  EXPECT_EQ(merge_with("/points/0/base", "elsewhere"),
            plan_file +
                ":/points/0/base: not a sweep plan written by cranebench: 'elsewhere' is not a "
                "base of the plan");
  EXPECT_FALSE(fs::exists(dir_ / "merged"));
  // The untampered plan merges.
  EXPECT_TRUE(MergeSweeps({dir_ / "good"}, dir_ / "merged").complete());
}

TEST_F(SweepRun, AnOutputDirectoryOfAnotherSweepIsRefused) {
  Run(dir_ / "out");
  file_ = WriteSweep("other.json", R"([
        {"name": "m", "pointer": "/plant/payload_mass_kg", "values": [0.5, 1.5]}])");
  EXPECT_EQ(ErrorOf([&] { Run(dir_ / "out"); }),
            (dir_ / "out" / "sweep.json").string() +
                ":/axes/1: the output directory holds a different sweep than '" + file_ +
                "' (it differs here): use another --out, or delete it to start over");
}

TEST_F(SweepRun, APointFileOfAnotherPointIsRefused) {
  Run(dir_ / "out");
  fs::copy_file(dir_ / "out" / "points" / "p0000.json", dir_ / "out" / "points" / "p0001.json",
                fs::copy_options::overwrite_existing);
  const std::string file = (dir_ / "out" / "points" / "p0001.json").string();
  EXPECT_EQ(ErrorOf([&] { Run(dir_ / "out"); }),
            file +
                ":/point: this file belongs to another sweep: point is 0, the plan says 1 "
                "(delete it, or use another output directory)");
}

TEST_F(SweepRun, TracesArePerPoint) {
  SweepSettings settings;
  settings.jobs = 2;
  settings.out_dir = dir_ / "out";
  settings.trace_every = 100;
  RunSweep(LoadSweep(file_), settings);
  for (const char* p : {"p0000", "p0003"}) {
    EXPECT_TRUE(fs::exists(dir_ / "out" / "traces" / p / "traces.h5")) << p;
  }
}

}  // namespace
}  // namespace cranebench
