// End-to-end: the real `cranebench` binary on short versions of the shipped scenarios (2-3 s of
// simulated time instead of 100 s), its outputs read back (metrics.json with nlohmann, traces.h5
// with the HDF5 C API, and with h5dump / h5py when they are installed), exit codes, and every
// bad-input path checked by its message on stderr and by the absence of output files.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "output/detail/hdf5_handles.hpp"
#include "output/hdf5_errors.hpp"
#include "scenarios/reader/scenario.hpp"
#include "sim/run_recorder.hpp"
#include "support/binary.hpp"
#include "support/environment.hpp"
#include "support/output_files.hpp"
#include "support/scratch_dir.hpp"

namespace cranebench {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using test_support::CliResult;
using test_support::Quote;
using test_support::ReadText;
using test_support::TreeNames;

const fs::path kSource = CRANEBENCH_SOURCE_DIR;
const std::vector<std::string> kLaws = {"proposed-asmc", "zhu-khayati-asmc", "ngo-hong-smc"};
const std::string kKnownControllers =
    "(known: proposed-asmc, zhu-khayati-asmc, ngo-hong-smc, passive); a law library is named by "
    "its path, or by <name> for <name>.so on CRANEBENCH_LAW_PATH or in the installed laws folder "
    "(`cranebench list` shows the folders)";

// "--gains:/: unknown gain set 'NAME' (shipped: paper, paper-saturated, ...)", from the shipped
// folder.
std::string UnknownGainSet(const std::string& name) {
  std::string known;
  for (const std::string& n : ShippedGainSetNames()) known += (known.empty() ? "" : ", ") + n;
  return "--gains:/: unknown gain set '" + name + "' (shipped: " + known + ")";
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

bool HasTemporary(const fs::path& dir) {
  for (const std::string& name : TreeNames(dir)) {
    if (name.find(".tmp") != std::string::npos) return true;
  }
  return false;
}

bool CommandAvailable(const std::string& command) {
  return std::system((command + " >/dev/null 2>&1").c_str()) == 0;
}

// ---------------------------------------------------------------------------------------------
// Reading traces.h5 back with the C API.

class H5Reader {
 public:
  explicit H5Reader(const fs::path& path) {
    DisableHdf5ErrorPrinting();
    file_ = H5FileId(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT));
    EXPECT_TRUE(file_.valid()) << "cannot open " << path;
  }
  bool ok() const { return file_.valid(); }
  hid_t id() const { return file_.get(); }

  bool Exists(const std::string& path) const {
    return H5Lexists(file_.get(), path.c_str(), H5P_DEFAULT) > 0 &&
           H5Oexists_by_name(file_.get(), path.c_str(), H5P_DEFAULT) > 0;
  }

  // Every object path below the root ("runs", "runs/harsh", ...), in name order.
  std::vector<std::string> Objects() const {
    std::vector<std::string> names;
    H5Lvisit(
        file_.get(), H5_INDEX_NAME, H5_ITER_INC,
        [](hid_t, const char* name, const H5L_info_t*, void* data) -> herr_t {
          static_cast<std::vector<std::string>*>(data)->push_back(name);
          return 0;
        },
        &names);
    return names;
  }
  bool IsDataset(const std::string& path) const {
    H5ObjectId object(H5Oopen(file_.get(), path.c_str(), H5P_DEFAULT));
    return object.valid() && H5Iget_type(object.get()) == H5I_DATASET;
  }

  struct Dataset {
    std::vector<hsize_t> dims;
    std::vector<double> data;
    bool is_double = false;
  };
  Dataset Read(const std::string& path) const {
    Dataset out;
    H5DatasetId dataset(H5Dopen2(file_.get(), path.c_str(), H5P_DEFAULT));
    EXPECT_TRUE(dataset.valid()) << path;
    if (!dataset.valid()) return out;
    H5DatatypeId type(H5Dget_type(dataset.get()));
    out.is_double = H5Tget_class(type.get()) == H5T_FLOAT && H5Tget_size(type.get()) == 8;
    H5DataspaceId space(H5Dget_space(dataset.get()));
    const int rank = H5Sget_simple_extent_ndims(space.get());
    out.dims.resize(static_cast<std::size_t>(std::max(rank, 0)));
    H5Sget_simple_extent_dims(space.get(), out.dims.data(), nullptr);
    hsize_t count = 1;
    for (hsize_t d : out.dims) count *= d;
    out.data.resize(count);
    if (count > 0) {
      EXPECT_GE(
          H5Dread(dataset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data.data()),
          0)
          << path;
    }
    return out;
  }

  bool HasAttribute(const std::string& object, const std::string& name) const {
    return H5Aexists_by_name(file_.get(), object.c_str(), name.c_str(), H5P_DEFAULT) > 0;
  }

  // Variable-length strings: one (scalar) or an array.
  std::vector<std::string> Strings(const std::string& object, const std::string& name) const {
    std::vector<std::string> out;
    H5AttributeId attribute(
        H5Aopen_by_name(file_.get(), object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT));
    EXPECT_TRUE(attribute.valid()) << object << " @" << name;
    if (!attribute.valid()) return out;
    H5DatatypeId stored(H5Aget_type(attribute.get()));
    EXPECT_EQ(H5Tget_class(stored.get()), H5T_STRING) << object << " @" << name;
    EXPECT_GT(H5Tis_variable_str(stored.get()), 0) << object << " @" << name;
    H5DataspaceId space(H5Aget_space(attribute.get()));
    const hssize_t count = H5Sget_simple_extent_npoints(space.get());
    H5DatatypeId memory(H5Tcopy(H5T_C_S1));
    H5Tset_size(memory.get(), H5T_VARIABLE);
    H5Tset_cset(memory.get(), H5T_CSET_UTF8);
    std::vector<char*> buffers(static_cast<std::size_t>(std::max<hssize_t>(count, 0)), nullptr);
    EXPECT_GE(H5Aread(attribute.get(), memory.get(), buffers.data()), 0);
    for (char* b : buffers) {
      out.emplace_back(b != nullptr ? b : "");
      H5free_memory(b);
    }
    return out;
  }
  std::string String(const std::string& object, const std::string& name) const {
    const std::vector<std::string> values = Strings(object, name);
    EXPECT_EQ(values.size(), 1u) << object << " @" << name;
    return values.empty() ? std::string() : values.front();
  }
  double Double(const std::string& object, const std::string& name) const {
    double value = NAN;
    H5AttributeId attribute(
        H5Aopen_by_name(file_.get(), object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT));
    EXPECT_TRUE(attribute.valid()) << object << " @" << name;
    if (attribute.valid()) H5Aread(attribute.get(), H5T_NATIVE_DOUBLE, &value);
    return value;
  }
  std::int64_t Int64(const std::string& object, const std::string& name) const {
    std::int64_t value = -1;
    H5AttributeId attribute(
        H5Aopen_by_name(file_.get(), object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT));
    EXPECT_TRUE(attribute.valid()) << object << " @" << name;
    if (attribute.valid()) H5Aread(attribute.get(), H5T_NATIVE_INT64, &value);
    return value;
  }

 private:
  H5FileId file_;
};

// ---------------------------------------------------------------------------------------------

// Each test in its own scratch directory (kept when the test fails): the binary runs in work/,
// which holds only what the test wrote and what cranebench wrote; capture/ takes its stdout and
// stderr.
class Cli : public test_support::ScratchTest {
 protected:
  Cli() : ScratchTest(test_support::ScratchDir::Keep::kOnFailure) {
    fs::create_directories(work_);
    fs::create_directories(dir_ / "capture");
  }

  // Runs the binary in the work directory with `args` (already shell-quoted where needed).
  CliResult Run(const std::string& args) {
    return test_support::RunCranebench(args, dir_ / "capture", work_);
  }

  // Writes work/<name>; returns `name`, the path relative to the work directory.
  std::string Write(const std::string& name, const std::string& text) {
    ScratchTest::Write("work/" + name, text);
    return name;
  }

  json Metrics(const std::string& out_dir) {
    return json::parse(ReadText(work_ / out_dir / "metrics.json"));
  }

  const fs::path work_ = dir_ / "work";
};

// The (scenario, controller, status) of each table row on stdout.
std::vector<std::vector<std::string>> TableRows(const std::string& out) {
  std::vector<std::vector<std::string>> rows;
  const std::set<std::string> laws = {"proposed-asmc", "zhu-khayati-asmc", "ngo-hong-smc",
                                      "passive"};
  for (const std::string& line : Lines(out)) {
    std::istringstream in(line);
    std::string scenario, controller, status;
    in >> scenario >> controller >> status;
    if (laws.count(controller) != 0) rows.push_back({scenario, controller, status});
  }
  return rows;
}

// Checks one `run` output directory: table, metrics.json, metrics.csv, traces.h5, no temporaries.
void ExpectRunOutputs(const CliResult& r, const fs::path& out_dir,
                      const std::vector<std::string>& scenarios, long samples, bool impact_window) {
  EXPECT_EQ(r.exit_code, 0) << r.err;
  std::vector<std::vector<std::string>> expected_rows;
  for (const std::string& s : scenarios) {
    for (const std::string& law : kLaws) expected_rows.push_back({s, law, "ok"});
  }
  EXPECT_EQ(TableRows(r.out), expected_rows) << r.out;

  const json metrics = json::parse(ReadText(out_dir / "metrics.json"));
  EXPECT_EQ(metrics["cranebench_version"], "0.1.0");
  const json& runs = metrics["runs"];
  ASSERT_EQ(runs.size(), expected_rows.size());
  for (std::size_t i = 0; i < runs.size(); ++i) {
    SCOPED_TRACE(expected_rows[i][0] + "/" + expected_rows[i][1]);
    EXPECT_EQ(runs[i]["scenario"], expected_rows[i][0]);
    EXPECT_EQ(runs[i]["controller"], expected_rows[i][1]);
    EXPECT_EQ(runs[i]["gains"], "paper-saturated");
    EXPECT_EQ(runs[i]["status"], "ok");
    EXPECT_TRUE(runs[i]["reason"].is_null());
    EXPECT_TRUE(runs[i]["failure_time_s"].is_null());
    EXPECT_EQ(runs[i]["samples"], samples);
    EXPECT_GT(runs[i]["solver"]["steps"].get<long>(), 0);
    EXPECT_EQ(runs[i]["metrics"]["w0.start_s"], 0.0);
    EXPECT_TRUE(runs[i]["metrics"]["w0.peak_swing_rad"].is_number());
    EXPECT_LE(runs[i]["metrics"]["max_abs_ux_N"].get<double>(), 50.0);  // paper-saturated limit
    EXPECT_EQ(runs[i]["metrics"].contains("w1.start_s"), impact_window);
    if (impact_window) {
      EXPECT_EQ(runs[i]["metrics"]["w1.start_s"], 1.0);
    }
    EXPECT_TRUE(runs[i]["timing"]["wall_time_s"].is_number());
  }

  const std::vector<std::string> csv = Lines(ReadText(out_dir / "metrics.csv"));
  ASSERT_EQ(csv.size(), runs.size() + 1);
  EXPECT_EQ(csv[0].rfind("scenario,controller,gains,status,reason,failure_time_s,steps,"
                         "rhs_evaluations,w0.start_s",
                         0),
            0u)
      << csv[0];
  const auto columns = std::count(csv[0].begin(), csv[0].end(), ',');
  for (std::size_t i = 1; i < csv.size(); ++i) {
    EXPECT_EQ(
        csv[i].rfind(
            expected_rows[i - 1][0] + "," + expected_rows[i - 1][1] + ",paper-saturated,ok,,,", 0),
        0u)
        << csv[i];
    EXPECT_EQ(std::count(csv[i].begin(), csv[i].end(), ','), columns) << csv[i];
  }

  EXPECT_TRUE(fs::is_regular_file(out_dir / "traces.h5"));
  EXPECT_EQ(TreeNames(out_dir),
            (std::vector<std::string>{"metrics.csv", "metrics.json", "traces.h5"}));
  EXPECT_FALSE(HasTemporary(out_dir));
  EXPECT_NE(r.out.find("wrote "), std::string::npos);
}

TEST_F(Cli, RunsShortVersionsOfEveryShippedScenario) {
  const CliResult waves =
      Run("run c1-waves c2-uncertainty c3-initial-swing --set /simulation/duration_s=2 --jobs 2 "
          "--out out1");
  ExpectRunOutputs(waves, work_ / "out1", {"c1-waves", "c2-uncertainty", "c3-initial-swing"}, 2001,
                   false);
  // The impact moved to t = 1 s so that it happens inside the short run: a second metric window.
  const CliResult impact =
      Run("run " + Quote((kSource / "scenarios" / "c4-impact.json").string()) +
          " harsh --set /simulation/duration_s=3 --set /disturbances/payload_pulses/0/start_s=1 "
          "--jobs 2 --out out2");
  ExpectRunOutputs(impact, work_ / "out2", {"c4-impact", "harsh"}, 3001, true);
}

TEST_F(Cli, Hdf5LayoutReadsBack) {
  const CliResult r =
      Run("run harsh --set /simulation/duration_s=2 --trace-every 10 --out out --jobs 2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const fs::path file = work_ / "out" / "traces.h5";
  H5Reader h5(file);
  ASSERT_TRUE(h5.ok());
  EXPECT_EQ(h5.String("/", "version"), "0.1.0");

  const Scenario scenario =
      LoadScenario(ShippedDataDir() / "harsh.json", {"/simulation/duration_s=2"});
  const GainSet gains = LoadGainSet("paper-saturated");
  constexpr std::size_t kRows = 201;  // samples 0..2000, every 10th
  for (const std::string& law : kLaws) {
    SCOPED_TRACE(law);
    const std::string group = "/runs/harsh/" + law;
    ASSERT_TRUE(h5.Exists(group));
    for (const TraceDatasetSpec& spec : TraceDatasets()) {
      SCOPED_TRACE(std::string(spec.name));
      const std::string path = group + "/" + std::string(spec.name);
      ASSERT_TRUE(h5.Exists(path));
      const H5Reader::Dataset d = h5.Read(path);
      EXPECT_TRUE(d.is_double);
      if (spec.name == "t") {
        EXPECT_EQ(d.dims, (std::vector<hsize_t>{kRows}));
      } else {
        EXPECT_EQ(d.dims, (std::vector<hsize_t>{kRows, spec.columns.size()}));
      }
      EXPECT_EQ(h5.String(path, "units"), std::string(spec.units));
      EXPECT_EQ(h5.Strings(path, "columns"),
                std::vector<std::string>(spec.columns.begin(), spec.columns.end()));
    }
    const H5Reader::Dataset q = h5.Read(group + "/q");
    ASSERT_EQ(q.dims, (std::vector<hsize_t>{kRows, 4}));
    EXPECT_EQ(h5.String(group + "/q", "units"), "m, m, rad, rad");
    EXPECT_EQ(h5.Strings(group + "/q", "columns"),
              (std::vector<std::string>{"x", "y", "delta", "theta"}));
    // Row 0 is the initial state of harsh (36) with c3's swing.
    EXPECT_EQ(std::vector<double>(q.data.begin(), q.data.begin() + 4),
              (std::vector<double>{0.3, 0.0, 0.25, -0.45}));
    const H5Reader::Dataset t = h5.Read(group + "/t");
    ASSERT_EQ(t.data.size(), kRows);
    for (std::size_t i = 0; i < kRows; ++i) {
      // t_k = k T_s exactly as the loop computes it: k * 0.001 with k = 10 i.
      ASSERT_EQ(t.data[i], static_cast<double>(10 * i) * 1e-3) << i;
    }
    const H5Reader::Dataset u = h5.Read(group + "/u");
    for (double v : u.data) ASSERT_LE(std::abs(v), 50.0);  // the applied force is limited

    EXPECT_EQ(h5.String(group, "status"), "ok");
    EXPECT_EQ(h5.String(group, "reason"), "");
    EXPECT_TRUE(std::isnan(h5.Double(group, "failure_time_s")));
    EXPECT_EQ(h5.String(group, "scenario"), "harsh");
    EXPECT_EQ(h5.String(group, "controller"), law);
    EXPECT_EQ(h5.String(group, "gains_name"), "paper-saturated");
    EXPECT_EQ(h5.String(group, "version"), "0.1.0");
    EXPECT_EQ(h5.Int64(group, "samples"), 2001);
    // The resolved documents, --set included, round-trip.
    EXPECT_EQ(json::parse(h5.String(group, "scenario_json")), scenario.resolved);
    EXPECT_EQ(json::parse(h5.String(group, "gains_json")), gains.resolved);
    const json solver = json::parse(h5.String(group, "solver_stats"));
    EXPECT_GT(solver.at("steps").get<long>(), 0);
    EXPECT_GT(solver.at("rhs_evaluations").get<long>(), 0);
    const json metrics = json::parse(h5.String(group, "metrics_json"));
    EXPECT_EQ(metrics.at("w0.start_s"), 0.0);
    EXPECT_TRUE(h5.HasAttribute(group, "wall_time_s"));
  }

  if (CommandAvailable("command -v h5dump")) {
    const fs::path header = dir_ / "capture" / "h5dump.txt";
    ASSERT_EQ(
        std::system(("h5dump -H " + Quote(file.string()) + " >" + Quote(header.string())).c_str()),
        0);
    const std::string text = ReadText(header);
    EXPECT_NE(text.find("GROUP \"proposed-asmc\""), std::string::npos);
    EXPECT_NE(text.find("DATASET \"q\""), std::string::npos);
    EXPECT_NE(text.find("DATASET \"t\""), std::string::npos);
    EXPECT_NE(text.find("DATASPACE  SIMPLE { ( 201, 4 ) / ( 201, 4 ) }"), std::string::npos);
    EXPECT_NE(text.find("H5T_IEEE_F64LE"), std::string::npos);
  } else {
    std::cout << "h5dump not on PATH: h5dump check skipped\n";
  }
}

// Readers other than ours: h5py sees natural shapes, str attributes, a list of str columns.
TEST_F(Cli, Hdf5ReadsBackInH5py) {
  if (!CommandAvailable("/usr/bin/python3 -c 'import h5py'")) {
    GTEST_SKIP() << "h5py is not importable by /usr/bin/python3";
  }
  const CliResult r =
      Run("run harsh --controllers proposed-asmc --set /simulation/duration_s=2 --trace-every 10 "
          "--out out");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string script = Write("check.py", R"(import json, sys
import h5py
with h5py.File(sys.argv[1], "r") as f:
    g = f["/runs/harsh/proposed-asmc"]
    q = g["q"]
    assert q.shape == (201, 4), q.shape
    assert q.dtype == "float64", q.dtype
    assert q.attrs["units"] == "m, m, rad, rad", repr(q.attrs["units"])
    assert [str(c) for c in q.attrs["columns"]] == ["x", "y", "delta", "theta"], q.attrs["columns"]
    assert g["t"].shape == (201,), g["t"].shape
    assert g["t"][-1] == 2.0, g["t"][-1]
    assert g["ship"].shape == (201, 9), g["ship"].shape
    assert g.attrs["status"] == "ok", g.attrs["status"]
    assert json.loads(g.attrs["scenario_json"])["simulation"]["duration_s"] == 2
    assert json.loads(g.attrs["solver_stats"])["steps"] > 0
    assert f.attrs["version"] == "0.1.0"
print("h5py ok")
)");
  const fs::path out = dir_ / "capture" / "h5py.txt";
  const int status = std::system(("/usr/bin/python3 " + Quote((work_ / script).string()) + " " +
                                  Quote((work_ / "out" / "traces.h5").string()) + " >" +
                                  Quote(out.string()) + " 2>&1")
                                     .c_str());
  EXPECT_EQ(status, 0) << ReadText(out);
  EXPECT_EQ(ReadText(out), "h5py ok\n");
}

TEST_F(Cli, TraceEveryControlsTheRowsAndZeroWritesNoTraceFile) {
  const std::string args = "run c1-waves --controllers passive --set /simulation/duration_s=2 ";
  ASSERT_EQ(Run(args + "--trace-every 1 --out full").exit_code, 0);
  ASSERT_EQ(Run(args + "--trace-every 7 --out seven").exit_code, 0);
  {
    H5Reader full(work_ / "full" / "traces.h5");
    EXPECT_EQ(full.Read("/runs/c1-waves/passive/q").dims, (std::vector<hsize_t>{2001, 4}));
    H5Reader seven(work_ / "seven" / "traces.h5");
    // k = 0, 7, ..., 1995: floor(2000 / 7) + 1 rows.
    EXPECT_EQ(seven.Read("/runs/c1-waves/passive/t").dims, (std::vector<hsize_t>{286}));
    EXPECT_EQ(seven.Read("/runs/c1-waves/passive/t").data.back(), 1995 * 1e-3);
  }
  // Metrics are computed at the full rate whatever the decimation.
  const json full = Metrics("full");
  const json seven = Metrics("seven");
  EXPECT_EQ(full["runs"][0]["metrics"], seven["runs"][0]["metrics"]);

  const CliResult none = Run(args + "--trace-every 0 --out none");
  ASSERT_EQ(none.exit_code, 0) << none.err;
  EXPECT_EQ(TreeNames(work_ / "none"), (std::vector<std::string>{"metrics.csv", "metrics.json"}));
  EXPECT_EQ(none.out.find("traces.h5"), std::string::npos);
  EXPECT_EQ(Metrics("none")["runs"][0]["metrics"], full["runs"][0]["metrics"]);
}

// 30 scenarios x 2 laws in one traces.h5: HDF5 reads back what it wrote once the file's metadata
// outgrows its caches, and through a write-only descriptor every such run exited 2 at the commit
// ("writing attribute 'version' of '/': read failed: Bad file descriptor"). The earlier outputs
// are replaced all together.
TEST_F(Cli, ManyTracedRunsGoInOneTraceFile) {
  const std::string scenario = R"({ "extends": "c1-waves", "simulation": { "duration_s": 0.05 } })";
  Write("d/s00.json", scenario);
  const std::string args = " --controllers ngo-hong-smc,passive --quiet --out out";
  ASSERT_EQ(Run("run d" + args).exit_code, 0);
  std::vector<std::string> groups;
  for (int i = 0; i < 30; ++i) {
    const std::string name = (i < 10 ? "s0" : "s") + std::to_string(i);
    Write("d/" + name + ".json", scenario);
    for (const char* law : {"ngo-hong-smc", "passive"}) {
      groups.push_back("/runs/" + name + "/" + law);
    }
  }
  const CliResult r = Run("run d" + args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_EQ(TreeNames(work_ / "out"),
            (std::vector<std::string>{"metrics.csv", "metrics.json", "traces.h5"}));
  EXPECT_EQ(Metrics("out")["runs"].size(), groups.size());
  EXPECT_EQ(Lines(ReadText(work_ / "out" / "metrics.csv")).size(), groups.size() + 1);
  H5Reader traces(work_ / "out" / "traces.h5");
  ASSERT_TRUE(traces.ok());
  EXPECT_EQ(traces.String("/", "version"), "0.1.0");
  for (const std::string& group : groups) {
    SCOPED_TRACE(group);
    EXPECT_EQ(traces.String(group, "status"), "ok");
    EXPECT_EQ(traces.Int64(group, "samples"), 51);
    EXPECT_FALSE(traces.Read(group + "/t").data.empty());
  }
}

// ---------------------------------------------------------------------------------------------
// Determinism: same inputs, bit-identical outputs, whatever the number of jobs
// (docs/design.md#simulation).

// The text with every `"wall_time_s": <number>` value replaced by 0.
std::string WithoutWallTimes(std::string text) {
  const std::string key = "\"wall_time_s\": ";
  for (std::size_t at = text.find(key); at != std::string::npos; at = text.find(key, at + 1)) {
    const std::size_t begin = at + key.size();
    std::size_t end = begin;
    while (end < text.size() && text[end] != '\0' &&
           std::strchr("+-0123456789.eE", text[end]) != nullptr) {
      ++end;
    }
    text.replace(begin, end - begin, "0");
  }
  return text;
}

json WithoutTiming(json metrics) {
  for (json& run : metrics["runs"]) run.erase("timing");
  return metrics;
}

// RunBatch returns the output timing; the command line prints it, on request only
// (scripts/time_matrix.sh reads the line).
TEST_F(Cli, OutputTimingIsPrintedOnlyWhenAsked) {
  const std::string args =
      "run c1-waves --controllers passive --quiet --set /simulation/duration_s=0.1 --out timing";
  const CliResult quiet = Run(args);
  ASSERT_EQ(quiet.exit_code, 0) << quiet.err;
  EXPECT_EQ(quiet.err.find("output timing"), std::string::npos) << quiet.err;
  const test_support::ScopedEnvironment timing("CRANEBENCH_OUTPUT_TIMING", "1");
  const CliResult timed = Run(args);
  ASSERT_EQ(timed.exit_code, 0) << timed.err;
  EXPECT_EQ(timed.err.rfind("cranebench: output timing: 1 run(s) in ", 0), 0u) << timed.err;
}

TEST_F(Cli, OutputsDoNotDependOnTheNumberOfJobs) {
  const std::string args = "run --set /simulation/duration_s=2 --trace-every 10";
  const CliResult one = Run(args + " --jobs 1 --out jobs1");
  ASSERT_EQ(one.exit_code, 0) << one.err;
  const CliResult two = Run(args + " --jobs 2 --out jobs2");
  ASSERT_EQ(two.exit_code, 0) << two.err;
  EXPECT_EQ(TableRows(one.out).size(), 15u);  // the shipped matrix, 5 × 3

  // metrics.json byte-identical once the wall times are gone.
  const std::string text1 = ReadText(work_ / "jobs1" / "metrics.json");
  const std::string text2 = ReadText(work_ / "jobs2" / "metrics.json");
  EXPECT_EQ(WithoutWallTimes(text1), WithoutWallTimes(text2));
  EXPECT_EQ(WithoutTiming(json::parse(text1)), WithoutTiming(json::parse(text2)));
  EXPECT_EQ(json::parse(text1)["runs"].size(), 15u);
  EXPECT_EQ(ReadText(work_ / "jobs1" / "metrics.csv"), ReadText(work_ / "jobs2" / "metrics.csv"));

  // Every dataset, byte for byte, and every run attribute but the wall time.
  H5Reader h1(work_ / "jobs1" / "traces.h5");
  H5Reader h2(work_ / "jobs2" / "traces.h5");
  const std::vector<std::string> objects = h1.Objects();
  ASSERT_EQ(objects, h2.Objects());
  std::size_t datasets = 0;
  for (const std::string& path : objects) {
    if (!h1.IsDataset(path)) continue;
    ++datasets;
    const H5Reader::Dataset a = h1.Read(path);
    const H5Reader::Dataset b = h2.Read(path);
    ASSERT_EQ(a.dims, b.dims) << path;
    ASSERT_EQ(a.data.size(), b.data.size()) << path;
    EXPECT_EQ(std::memcmp(a.data.data(), b.data.data(), a.data.size() * sizeof(double)), 0) << path;
  }
  EXPECT_EQ(datasets, 15 * TraceDatasets().size());
  for (const std::string& scenario : PaperScenarioNames()) {
    for (const std::string& law : kLaws) {
      const std::string group = "/runs/" + scenario + "/" + law;
      for (const char* name : {"status", "reason", "scenario_json", "gains_json", "solver_stats",
                               "metrics_json", "version"}) {
        EXPECT_EQ(h1.String(group, name), h2.String(group, name)) << group << " @" << name;
      }
      EXPECT_EQ(h1.Int64(group, "samples"), h2.Int64(group, "samples"));
    }
  }
}

// ---------------------------------------------------------------------------------------------
// A failing run is data: literal paper gains on harsh (docs/design.md#controllers).

TEST_F(Cli, FailingRunsAreReportedAndTheOthersGoOn) {
  const CliResult r = Run("run harsh --gains paper --set /simulation/duration_s=2 --out out");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_EQ(TableRows(r.out),
            (std::vector<std::vector<std::string>>{{"harsh", "proposed-asmc", "failed"},
                                                   {"harsh", "zhu-khayati-asmc", "failed"},
                                                   {"harsh", "ngo-hong-smc", "ok"}}));
  EXPECT_NE(r.out.find("    failed at t = 0 s: control force non-finite or above 1e+09 N"),
            std::string::npos)
      << r.out;

  const json runs = Metrics("out")["runs"];
  ASSERT_EQ(runs.size(), 3u);
  for (int i = 0; i < 2; ++i) {
    SCOPED_TRACE(runs[i]["controller"].get<std::string>());
    EXPECT_EQ(runs[i]["gains"], "paper");
    EXPECT_EQ(runs[i]["status"], "failed");
    EXPECT_EQ(runs[i]["reason"].get<std::string>().rfind(
                  "control force non-finite or above 1e+09 N (u_cmd = [", 0),
              0u)
        << runs[i]["reason"];
    EXPECT_EQ(runs[i]["failure_time_s"], 0.0);
    EXPECT_EQ(runs[i]["samples"], 1);
  }
  EXPECT_EQ(runs[2]["controller"], "ngo-hong-smc");
  EXPECT_EQ(runs[2]["status"], "ok");
  EXPECT_TRUE(runs[2]["reason"].is_null());
  EXPECT_TRUE(runs[2]["failure_time_s"].is_null());
  EXPECT_EQ(runs[2]["samples"], 2001);

  const std::vector<std::string> csv = Lines(ReadText(work_ / "out" / "metrics.csv"));
  ASSERT_EQ(csv.size(), 4u);
  // The reason holds commas: a quoted CSV field.
  EXPECT_EQ(csv[1].rfind("harsh,proposed-asmc,paper,failed,\"control force non-finite", 0), 0u)
      << csv[1];
  EXPECT_EQ(csv[3].rfind("harsh,ngo-hong-smc,paper,ok,,,", 0), 0u);

  H5Reader h5(work_ / "out" / "traces.h5");
  EXPECT_EQ(h5.String("/runs/harsh/proposed-asmc", "status"), "failed");
  EXPECT_EQ(h5.String("/runs/harsh/proposed-asmc", "reason"), runs[0]["reason"]);
  EXPECT_EQ(h5.Double("/runs/harsh/proposed-asmc", "failure_time_s"), 0.0);
  EXPECT_EQ(h5.Read("/runs/harsh/proposed-asmc/q").dims, (std::vector<hsize_t>{1, 4}));
  EXPECT_EQ(h5.String("/runs/harsh/ngo-hong-smc", "status"), "ok");
  EXPECT_FALSE(HasTemporary(work_ / "out"));
}

// ---------------------------------------------------------------------------------------------
// Bad input: exit 2, the message on stderr, nothing written.

struct BadInputCase {
  std::string name;
  std::map<std::string, std::string> files;  // written into the work directory
  std::string args;
  std::string message;  // the whole stderr is "cranebench: error: <message>\n"
};

const std::string kShortRun = " --set /simulation/duration_s=0.1 --out out";

std::vector<BadInputCase> BadInputCases() {
  return {
      {"unknown_key",
       {{"s.json", R"({ "extends": "harsh", "plant": { "payload_mas_kg": 1.0 } })"}},
       "run s.json" + kShortRun,
       "s.json:/plant/payload_mas_kg: unknown key 'payload_mas_kg' (did you mean "
       "'payload_mass_kg'?)"},
      {"wrong_type",
       {{"s.json", R"({ "extends": "c1-waves", "plant": { "payload_mass_kg": "heavy" } })"}},
       "run s.json" + kShortRun,
       "s.json:/plant/payload_mass_kg: expected a number, got string"},
      {"out_of_range",
       {{"harsh.json", R"({ "extends": "c4-impact", "plant": { "payload_mass_kg": -1 } })"}},
       "run harsh.json" + kShortRun,
       "harsh.json:/plant/payload_mass_kg: must be > 0, got -1"},
      {"non_physical_sample_period",
       {},
       "run c1-waves --set /simulation/sample_period_s=0 --out out",
       "--set:/simulation/sample_period_s: must be > 0, got 0"},
      {"malformed_json",
       {{"s.json",
         "{\n  \"extends\": \"c1-waves\",\n  \"plant\": { \"payload_mass_kg\": 1.0, }\n}\n"}},
       "run s.json" + kShortRun,
       "s.json:/: malformed JSON at line 3, column 38: syntax error while parsing object key - "
       "unexpected '}'; expected string literal"},
      {"missing_extends_target",
       {{"s.json", R"({ "extends": "nowhere.json" })"}},
       "run s.json" + kShortRun,
       "s.json:/extends: cannot open 'nowhere.json': No such file or directory"},
      {"extends_cycle",
       {{"a.json", R"({ "extends": "b.json" })"}, {"b.json", R"({ "extends": "a.json" })"}},
       "run a.json" + kShortRun,
       "b.json:/extends: cycle in extends: a.json -> b.json -> a.json"},
      {"missing_scenario_file",
       {},
       "run nofile.json" + kShortRun,
       "nofile.json:/: cannot open file: No such file or directory"},
      {"unknown_controller",
       {},
       "run c1-waves --controllers proposed-asmc,pid" + kShortRun,
       "--controllers:/: unknown controller 'pid' " + kKnownControllers},
      {"unknown_gain_set", {}, "run c1-waves --gains nope" + kShortRun, UnknownGainSet("nope")},
      {"bad_gain_file",
       {{"g.json", R"({ "extends": "paper", "lambda3": [-21, -16] })"}},
       "run c1-waves --gains g.json" + kShortRun,
       "g.json:/lambda3/0: must have the sign of lambda2/0 (condition (14)), got -21"},
      {"bad_set_pointer",
       {},
       "run c1-waves --set /plnt/payload_mass_kg=1 --out out",
       "--set:/plnt/payload_mass_kg: '/plnt' does not exist in '" +
           (kSource / "scenarios" / "c1-waves.json").string() + "' (did you mean '/plant'?)"},
      {"output_parent_is_a_file",
       {{"afile", "not a directory"}},
       "run c1-waves --set /simulation/duration_s=0.1 --out afile/out",
       "cannot create output directory 'afile/out': Not a directory"},
      {"controller_listed_twice_in_the_scenario",
       {{"s.json", R"({ "extends": "c1-waves", "controllers": ["passive", "passive"] })"}},
       "run s.json" + kShortRun,
       "s.json:/controllers: controller 'passive' listed twice"},
      // validate accepted it and run failed with "internal error: HDF5 path '/runs/./...'".
      {"scenario_name_that_cannot_label_runs",
       {{"..json", R"({ "extends": "c1-waves" })"}},
       "run ..json" + kShortRun,
       "..json:/: the scenario name '.' (the file name without .json) cannot label runs (HDF5 "
       "groups /runs/<scenario>): rename the file"},
      {"scenario_given_twice",
       {},
       "run c1-waves c1-waves" + kShortRun,
       (kSource / "scenarios" / "c1-waves.json").string() +
           ":/: scenario name 'c1-waves' given twice in one run"},
  };
}

// A null cell of the stdout table says what null means for its metric: "never" only for a t_red
// that did not settle; "run<5s" for the tracking error after 5 s of a shorter run; "-" where the
// run has no sample to compute it from (chattering needs two).
TEST_F(Cli, TheTableSaysWhatANullMeans) {
  const CliResult r =
      Run("run harsh --gains paper --controllers proposed-asmc,ngo-hong-smc --trace-every 0 "
          "--set /simulation/duration_s=2 --out out");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  std::vector<std::vector<std::string>> rows;
  for (const std::string& line : Lines(r.out)) {
    std::istringstream in(line);
    std::vector<std::string> cells;
    for (std::string cell; in >> cell;) cells.push_back(cell);
    if (cells.size() == 12 && cells[0] == "harsh") rows.push_back(cells);
  }
  ASSERT_EQ(rows.size(), 2u) << r.out;
  // scenario controller status tred.02 tred.05 tred10% peak impact rms_e>5s max|u| chatter wall
  const std::vector<std::string> failed = rows[0];  // failed at its first sample
  EXPECT_EQ((std::vector<std::string>(failed.begin() + 1, failed.begin() + 11)),
            (std::vector<std::string>{"proposed-asmc", "failed", "never", "never", "never",
                                      failed[6], "-", "run<5s", failed[9], "-"}))
      << r.out;
  EXPECT_NE(failed[6], "-");  // its one sample has a peak
  const std::vector<std::string> ok = rows[1];
  EXPECT_EQ(ok[2], "ok");
  EXPECT_EQ(ok[7], "-") << r.out;  // no impact window inside 2 s
  EXPECT_EQ(ok[8], "run<5s") << r.out;
  EXPECT_NE(ok[10], "-") << r.out;
}

TEST_F(Cli, BadInputExitsTwoWithTheMessageAndWritesNothing) {
  for (const BadInputCase& c : BadInputCases()) {
    SCOPED_TRACE(c.name);
    fs::remove_all(work_);
    fs::create_directories(work_);
    std::vector<std::string> written;
    for (const auto& [name, text] : c.files) written.push_back(Write(name, text));
    std::sort(written.begin(), written.end());
    const CliResult r = Run(c.args);
    EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
    EXPECT_EQ(r.err, "cranebench: error: " + c.message + "\n");
    EXPECT_EQ(r.out, "");
    // Nothing appeared: no out/ directory, no metrics, no traces, no temporaries.
    EXPECT_EQ(TreeNames(work_), written);
  }
}

// An output that cannot be committed (a directory holds its name): refused before any run, no
// temporary remains and nothing appears under the final names.
TEST_F(Cli, UncommittableTraceFileLeavesNoTemporary) {
  fs::create_directories(work_ / "out" / "traces.h5");  // a directory where the file should go
  const CliResult r =
      Run("run c1-waves --controllers passive --set /simulation/duration_s=0.1 --out out");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err,
            "cranebench: error: cannot write output file 'out/traces.h5': a directory or other "
            "non-file is in the way (the earlier outputs were left as they were)\n");
  EXPECT_EQ(TreeNames(work_ / "out"), std::vector<std::string>{"traces.h5"});
}

TEST_F(Cli, UsageErrorsExitTwo) {
  const CliResult unknown = Run("run c1-waves --bogus");
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.err.find("The following argument was not expected: --bogus"), std::string::npos)
      << unknown.err;
  const CliResult none = Run("");
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.err.find("A subcommand is required"), std::string::npos) << none.err;
  const CliResult bad_number = Run("run c1-waves --trace-every -3");
  EXPECT_EQ(bad_number.exit_code, 2);
  const CliResult no_files = Run("validate");
  EXPECT_EQ(no_files.exit_code, 2);
  EXPECT_NE(no_files.err.find("files is required"), std::string::npos) << no_files.err;
  EXPECT_EQ(TreeNames(work_), std::vector<std::string>{});
}

// ---------------------------------------------------------------------------------------------
// Found by these tests and fixed in harness/batch/batch.cpp:
//
// A controller listed twice (--controllers passive,passive, or twice in a scenario's
// "controllers") used to be accepted; the second HDF5 group write then failed after all the work,
// and with --jobs > 1 HDF5's own error stack was printed (error printing is per thread). Now it is
// an input error before any run.
TEST_F(Cli, DuplicateControllerIsAnInputError) {
  const CliResult r =
      Run("run c1-waves --controllers passive,passive --set /simulation/duration_s=0.1 --jobs 2 "
          "--out out");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err.find("HDF5-DIAG"), std::string::npos) << r.err;
  EXPECT_EQ(r.err, "cranebench: error: --controllers:/: controller 'passive' listed twice\n");
  EXPECT_EQ(TreeNames(work_), std::vector<std::string>{});
}

// metrics.json cannot be committed (here a directory holds its name): traces.h5 used to be renamed
// already and stayed. Now the folder is checked before any run and nothing is written.
TEST_F(Cli, FailedMetricsCommitLeavesNoTraces) {
  fs::create_directories(work_ / "out" / "metrics.json");
  const CliResult r =
      Run("run c1-waves --controllers passive --set /simulation/duration_s=0.1 --out out");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err,
            "cranebench: error: cannot write output file 'out/metrics.json': a directory or other "
            "non-file is in the way (the earlier outputs were left as they were)\n");
  EXPECT_EQ(TreeNames(work_ / "out"), std::vector<std::string>{"metrics.json"});
}

// ---------------------------------------------------------------------------------------------
// validate, list, --version, --help

TEST_F(Cli, ValidateAcceptsEveryShippedFile) {
  std::string args = "validate";
  std::vector<std::string> expected;
  for (const std::string& name : ShippedScenarioNames()) {
    const std::string path = (ShippedDataDir() / (name + ".json")).string();
    args += " " + Quote(path);
    expected.push_back(path + ": ok (scenario '" + name + "', 100 s, gains 'paper-saturated')");
  }
  for (const std::string& name : ShippedGainSetNames()) {
    const std::string path = (ShippedDataDir() / "gains" / (name + ".json")).string();
    args += " " + Quote(path);
    expected.push_back(path + ": ok (gain set '" + name + "')");
  }
  const CliResult r = Run(args);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(Lines(r.out), expected);
  EXPECT_EQ(r.err, "");
  EXPECT_EQ(TreeNames(work_), std::vector<std::string>{});  // validate writes nothing
}

TEST_F(Cli, ValidateReportsABadFile) {
  Write("s.json", R"({ "extends": "c1-waves", "plant": { "rope_length_m": 0 } })");
  const CliResult r = Run("validate s.json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "cranebench: error: s.json:/plant/rope_length_m: must be > 0, got 0\n");
  Write("gains/g.json", R"({ "extends": "paper", "lambda1": [-1, 150] })");
  const CliResult g = Run("validate gains/g.json");
  EXPECT_EQ(g.exit_code, 2);
  EXPECT_EQ(g.err, "cranebench: error: gains/g.json:/lambda1/0: must be > 0, got -1\n");
  // The scenario's gain set is checked too, and named at the scenario's /gains.
  Write("t.json", R"({ "extends": "c1-waves", "gains": "nope" })");
  const CliResult t = Run("validate t.json");
  EXPECT_EQ(t.exit_code, 2);
  const std::string no_file = "--gains:/";
  EXPECT_EQ(t.err, "cranebench: error: t.json:/gains" +
                       UnknownGainSet("nope").substr(no_file.size()) + "\n");
  // The scenario name rule is the loader's: validate refuses what run cannot run.
  Write("..json", R"({ "extends": "c1-waves" })");
  const CliResult dot = Run("validate ..json");
  EXPECT_EQ(dot.exit_code, 2);
  EXPECT_EQ(dot.err,
            "cranebench: error: ..json:/: the scenario name '.' (the file name without .json) "
            "cannot label runs (HDF5 groups /runs/<scenario>): rename the file\n");
  // --set applies to validate as to run.
  const CliResult set = Run("validate s.json --set /plant/rope_length_m=0.3");
  EXPECT_EQ(set.exit_code, 0) << set.err;
  EXPECT_EQ(set.out, "s.json: ok (scenario 's', 100 s, gains 'paper-saturated')\n");
}

// validate refuses a controller listed twice with run's message, at the file that lists it.
TEST_F(Cli, ValidateRefusesAControllerListedTwice) {
  Write("s.json",
        R"({ "extends": "c1-waves", "controllers": ["passive", "ngo-hong-smc", "passive"] })");
  const CliResult r = Run("validate s.json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "cranebench: error: s.json:/controllers: controller 'passive' listed twice\n");
  Write("t.json", R"({ "extends": "s.json", "description": "inherits the list" })");
  const CliResult t = Run("validate t.json");
  EXPECT_EQ(t.exit_code, 2);
  EXPECT_EQ(t.err, "cranebench: error: s.json:/controllers: controller 'passive' listed twice\n");
}

TEST_F(Cli, ListNamesEveryScenarioControllerAndGainSet) {
  const CliResult r = Run("list");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const std::vector<std::string> lines = Lines(r.out);
  auto has_line = [&](const std::string& line) {
    return std::find(lines.begin(), lines.end(), line) != lines.end();
  };
  for (const std::string& name : ShippedScenarioNames()) EXPECT_TRUE(has_line("  " + name)) << name;
  for (const char* law : {"proposed-asmc", "zhu-khayati-asmc", "ngo-hong-smc", "passive"}) {
    EXPECT_TRUE(has_line(std::string("  ") + law)) << law;
  }
  EXPECT_GE(ShippedGainSetNames().size(), 2u);
  for (const std::string& gains : ShippedGainSetNames()) {
    EXPECT_TRUE(has_line("  " + gains)) << gains;
  }
  EXPECT_NE(r.out.find("scenarios ("), std::string::npos);
  EXPECT_NE(r.out.find("controllers:"), std::string::npos);
  EXPECT_NE(r.out.find("gain sets ("), std::string::npos);
}

// `list` names every scenario file of the data folder: rig-harsh was left out (the names were kept
// by hand), and so was any file of a data folder of one's own; `run --help` names every gain set.
TEST_F(Cli, ListAndHelpNameTheFilesOfTheDataFolder) {
  const CliResult shipped = Run("list");
  EXPECT_EQ(shipped.exit_code, 0) << shipped.err;
  EXPECT_NE(shipped.out.find("\n  rig-harsh\n      The harsh conditions"), std::string::npos)
      << shipped.out;

  fs::copy(kSource / "scenarios", dir_ / "data", fs::copy_options::recursive);
  ScratchTest::Write("data/mine.json", R"({ "extends": "c1-waves", "description": "Mine." })");
  ScratchTest::Write("data/gains/my-gains.json",
                     R"({ "extends": "paper", "description": "My gains." })");
  const test_support::ScopedEnvironment env("CRANEBENCH_DATA_DIR", (dir_ / "data").string());
  const CliResult own = Run("list");
  EXPECT_EQ(own.exit_code, 0) << own.err;
  EXPECT_NE(own.out.find("\n  mine\n      Mine.\n  rig-harsh\n"), std::string::npos) << own.out;
  EXPECT_NE(own.out.find("\n  my-gains\n      My gains.\n  paper\n"), std::string::npos) << own.out;
  const CliResult unknown = Run("run nope");
  EXPECT_EQ(unknown.err,
            "cranebench: error: nope:/: unknown shipped scenario 'nope' (shipped: c1-waves, "
            "c2-uncertainty, c3-initial-swing, c4-impact, harsh, mine, rig-harsh; a file needs a "
            "'/' or a .json suffix)\n");
  for (const std::string command : {"run", "analyze"}) {
    const CliResult help = Run(command + " --help");
    EXPECT_NE(
        help.out.find(
            "Gain set: shipped name (my-gains, paper, paper-saturated, retuned) or JSON file"),
        std::string::npos)
        << help.out;
  }
  EXPECT_EQ(TreeNames(work_), std::vector<std::string>{});
}

// A data folder that cannot serve: the message names the folder, why it is the one in use and
// what is wrong with it. It said "unknown shipped scenario 'c1-waves' (shipped: c1-waves, ...)",
// and "unknown gain set 'paper-saturated' (shipped: )" for a scenario named by path.
TEST_F(Cli, DataFolderProblemsNameTheFolderWhyAndWhat) {
  fs::create_directories(dir_ / "empty");
  fs::create_directories(dir_ / "fifo");
  ASSERT_EQ(::mkfifo((dir_ / "fifo" / "c1-waves.json").c_str(), 0600), 0);
  Write("s.json", "{}");
  const std::string empty = (dir_ / "empty").string();
  const std::string missing = (dir_ / "missing").string();
  const std::string fifo = (dir_ / "fifo").string();
  const std::string from = "' (from CRANEBENCH_DATA_DIR)";
  const std::string unknown_c1 =
      "c1-waves:/: unknown shipped scenario 'c1-waves': the data folder '";
  struct Case {
    std::string data_dir, args, message;
  };
  const std::vector<Case> cases = {
      {empty, "run c1-waves", unknown_c1 + empty + from + " holds no scenario (*.json)"},
      {missing, "run c1-waves", unknown_c1 + missing + from + " does not exist"},
      {missing, "run", unknown_c1 + missing + from + " does not exist"},  // the paper set
      {"data", "run c1-waves",
       unknown_c1 + "data' (from CRANEBENCH_DATA_DIR, relative to the working directory '" +
           fs::canonical(work_).string() + "') does not exist"},
      {fifo, "run c1-waves",
       "c1-waves:/: shipped scenario 'c1-waves': '" + fifo +
           "/c1-waves.json' in the data folder '" + fifo + from +
           " is not a regular file (a FIFO or pipe)"},
      {missing, "validate ./s.json",
       "./s.json:/gains: unknown shipped gain set 'paper-saturated': the data folder '" + missing +
           from + " does not exist"},
      {missing, "list",
       missing + ":/: cannot list the shipped files: the data folder '" + missing + from +
           " does not exist"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.data_dir + ": " + c.args);
    const test_support::ScopedEnvironment env("CRANEBENCH_DATA_DIR", c.data_dir);
    const CliResult r = Run(c.args);
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.err, "cranebench: error: " + c.message + "\n");
    EXPECT_EQ(r.out, "");
    EXPECT_EQ(TreeNames(work_), std::vector<std::string>{"s.json"});
  }
}

// A folder's *.json entries are read as if each were named: a FIFO, a dangling link or a folder
// named *.json in it was skipped (exit 0, fewer runs) where the same file named is exit 2.
TEST_F(Cli, AFolderEntryIsReadAsIfNamed) {
  const std::string args = " --controllers passive --set /simulation/duration_s=0.1 --out out";
  struct Case {
    std::string name;
    std::function<void(const fs::path&)> make;
    std::string reason;
  };
  const std::vector<Case> cases = {
      {"fifo", [](const fs::path& p) { ASSERT_EQ(::mkfifo(p.c_str(), 0600), 0); },
       "cannot open file: not a regular file (a FIFO or pipe)"},
      {"dangling_link", [](const fs::path& p) { fs::create_symlink("nowhere.json", p); },
       "cannot open file: No such file or directory"},
      {"folder", [](const fs::path& p) { fs::create_directories(p); },
       "cannot open file: Is a directory"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    fs::remove_all(work_);
    fs::create_directories(work_);
    Write("d/a.json", R"({ "extends": "c1-waves" })");
    c.make(work_ / "d" / "b.json");
    const std::vector<std::string> before = TreeNames(work_);
    const CliResult folder = Run("run d" + args);
    EXPECT_EQ(folder.exit_code, 2) << folder.out;
    EXPECT_EQ(folder.err, "cranebench: error: d/b.json:/: " + c.reason + "\n");
    if (c.name != "folder") {  // a folder named directly is a folder of scenarios
      const CliResult named = Run("run d/b.json" + args);
      EXPECT_EQ(named.exit_code, 2);
      EXPECT_EQ(named.err, folder.err);
    }
    EXPECT_EQ(TreeNames(work_), before);  // nothing written
  }
}

// --set on a folder's file that lacks the parent names that file, and says when it is no scenario
// at all. It said "--set:/simulation/duration_s: '/simulation' does not exist" for each.
TEST_F(Cli, SetWithAMissingParentNamesTheFileAndItsKind) {
  struct Case {
    std::string name, text, hint;
  };
  const std::vector<Case> cases = {
      {"empty.json", "{}", ""},
      {"paper.json", ReadText(kSource / "scenarios" / "gains" / "paper.json"),
       " (this looks like a gain set, not a scenario: give it with --gains, or name it in a "
       "\"gains\" member; `validate` reads a file as a gain set when it sits in a folder named "
       "gains/)"},
      {"lambda.json", ReadText(kSource / "scenarios" / "sweeps" / "lambda.json"),
       " (this looks like a sweep file, not a scenario: run it with `cranebench sweep`, or name "
       "it in a tune's {\"training\": {\"sweep\": ...}})"},
      {"metrics.json", R"({"cranebench_version": "0.1.0", "runs": []})",
       " (this looks like a metrics file, not a scenario: an output of cranebench, not an "
       "input)"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    fs::remove_all(work_);
    fs::create_directories(work_);
    Write("d/" + c.name, c.text);
    const CliResult r = Run("run d --set /simulation/duration_s=5 --out out");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.err,
              "cranebench: error: --set:/simulation/duration_s: '/simulation' does not "
              "exist in 'd/" +
                  c.name + "'" + c.hint + "\n");
    EXPECT_FALSE(fs::exists(work_ / "out"));
  }
}

TEST_F(Cli, VersionAndHelp) {
  const CliResult version = Run("--version");
  EXPECT_EQ(version.exit_code, 0);
  EXPECT_EQ(version.out, "cranebench 0.1.0\n");
  const CliResult help = Run("--help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("Examples:"), std::string::npos) << help.out;
  EXPECT_NE(help.out.find("cranebench run"), std::string::npos);
  EXPECT_NE(help.out.find("Exit codes: 0 all runs ok, 1 a run failed, 2 bad input"),
            std::string::npos)
      << help.out;
  for (const char* command : {"run", "validate", "list"}) {
    EXPECT_NE(help.out.find(command), std::string::npos) << command;
  }
  const CliResult run_help = Run("run --help");
  EXPECT_EQ(run_help.exit_code, 0);
  for (const char* option :
       {"--controllers", "--gains", "--jobs", "--out", "--trace-every", "--set"}) {
    EXPECT_NE(run_help.out.find(option), std::string::npos) << option;
  }
}

}  // namespace
}  // namespace cranebench
