// `cranebench sweep` and `cranebench merge` through the real binary: three shards run as separate
// processes and merged equal the unsharded sweep bit for bit (wall times aside), Ctrl-C keeps the
// finished points and exits 130, the same command resumes, bad input is exit 2 with its location.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "support/binary.hpp"
#include "support/output_files.hpp"
#include "support/scratch_dir.hpp"

namespace {

namespace fs = std::filesystem;
namespace test_support = cranebench::test_support;
using nlohmann::json;
using test_support::CliResult;
using test_support::kCranebench;
using test_support::ReadText;
using test_support::RunCranebench;
using test_support::WithoutTiming;

class SweepCli : public test_support::ScratchTest {
 protected:
  CliResult Run(const std::string& args) { return RunCranebench(args, dir_); }
};

// 3 masses × 2 draws of the roll phase = 6 points, 2 controllers, 2 s runs.
constexpr const char* kSmallSweep = R"({
  "description": "CLI test sweep",
  "base": "c1-waves",
  "gains": "retuned",
  "set": ["/simulation/duration_s=2"],
  "controllers": ["proposed-asmc", "ngo-hong-smc"],
  "seed": 3,
  "axes": [
    {"name": "m", "pointer": "/plant/payload_mass_kg", "values": [0.5, 1.0, 1.5]},
    {"name": "phase", "pointer": "/ship/roll_deg/harmonics/0/phase_rad",
     "random": {"distribution": "uniform", "low": 0, "high": 6.283185307179586, "samples": 2}}
  ]
})";

TEST_F(SweepCli, ThreeShardProcessesMergeIntoTheUnshardedSweepBitForBit) {
  const std::string sweep = Write("small.json", kSmallSweep);
  const CliResult all = Run("sweep " + sweep + " --jobs 2 -q --out " + Path("all"));
  ASSERT_EQ(all.exit_code, 0) << all.out << all.err;
  EXPECT_NE(all.out.find("throughput: 12 runs (6 points) in "), std::string::npos) << all.out;
  EXPECT_NE(all.out.find(" runs/s"), std::string::npos) << all.out;
  EXPECT_NE(all.out.find("m=0.5"), std::string::npos) << all.out;

  // The three shards at once, as three processes (one job each).
  std::string shards;
  for (int k = 0; k < 3; ++k) {
    shards += kCranebench + " sweep " + sweep + " --jobs 1 -q --shard " + std::to_string(k) +
              "/3 --out " + Path("shard" + std::to_string(k)) + " > " +
              Path("out" + std::to_string(k)) + " 2>&1 & ";
  }
  ASSERT_EQ(std::system(("sh -c '" + shards + "wait'").c_str()), 0);
  for (int k = 0; k < 3; ++k) {
    const json agg = json::parse(ReadText(dir_ / ("shard" + std::to_string(k)) / "aggregate.json"));
    EXPECT_EQ(agg.at("points_finished"), 2) << ReadText(dir_ / ("out" + std::to_string(k)));
    EXPECT_EQ(agg.at("shard"), std::to_string(k) + "/3");
  }
  const CliResult merge = Run("merge " + Path("shard0") + " " + Path("shard1") + " " +
                              Path("shard2") + " --out " + Path("merged"));
  ASSERT_EQ(merge.exit_code, 0) << merge.out << merge.err;
  EXPECT_NE(merge.out.find("merged 6 of 6 points from 3 directories"), std::string::npos)
      << merge.out;

  const fs::path a = dir_ / "all", m = dir_ / "merged";
  EXPECT_EQ(ReadText(m / "aggregate.json"), ReadText(a / "aggregate.json"));
  EXPECT_EQ(ReadText(m / "metrics.csv"), ReadText(a / "metrics.csv"));
  EXPECT_EQ(ReadText(m / "sweep.json"), ReadText(a / "sweep.json"));
  const json metrics_all = json::parse(ReadText(a / "metrics.json"));
  EXPECT_EQ(WithoutTiming(json::parse(ReadText(m / "metrics.json"))), WithoutTiming(metrics_all));
  EXPECT_EQ(metrics_all.at("runs").size(), 12u);
  for (const auto& e : fs::directory_iterator(a / "points")) {
    EXPECT_EQ(WithoutTiming(json::parse(ReadText(m / "points" / e.path().filename()))),
              WithoutTiming(json::parse(ReadText(e.path()))))
        << e.path();
  }
  // The merge found every point, so its table is the unsharded one.
  EXPECT_EQ(merge.out.substr(0, merge.out.find("\nwrote")),
            all.out.substr(0, all.out.find("\nwrote")));
}

TEST_F(SweepCli, CtrlCKeepsFinishedPointsExits130AndTheSameCommandResumes) {
  // 16 points of 20 s on one job (each ~0.3 s of CPU, several times that under the sanitizers): the
  // signal goes out once the first point file exists, and the 15 points still to run leave seconds
  // of margin even on a loaded machine, so the sweep cannot finish before it. The integrator is
  // pinned (RK4, 20 steps per sample) so that the margin does not shrink with faster defaults.
  const std::string sweep = Write("long.json", R"({
    "base": "c1-waves", "gains": "retuned", "set": ["/simulation/duration_s=20"],
    "integrator": {"method": "rk4", "rk4_substeps": 20},
    "controllers": ["ngo-hong-smc"],
    "axes": [{"pointer": "/plant/payload_mass_kg", "linspace": [0.5, 2.0, 16]}]})");
  const std::string out = Path("out");
  const pid_t pid =
      test_support::Spawn({kCranebench, "sweep", sweep, "--jobs", "1", "-q", "--out", out},
                          Path("stdout"), Path("stderr"));
  ASSERT_GT(pid, 0);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!fs::exists(fs::path(out) / "points" / "p0000.json") &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 130) << ReadText(dir_ / "stderr");
  EXPECT_NE(ReadText(dir_ / "stderr").find("cranebench: interrupted: "), std::string::npos)
      << ReadText(dir_ / "stderr");

  std::size_t kept = 0;
  for (const auto& e : fs::directory_iterator(fs::path(out) / "points")) {
    EXPECT_EQ(e.path().extension(), ".json") << e.path();  // no temporaries left behind
    EXPECT_TRUE(json::accept(ReadText(e.path()))) << e.path();
    ++kept;
  }
  EXPECT_GE(kept, 1u);
  EXPECT_LT(kept, 16u);
  EXPECT_FALSE(json::parse(ReadText(fs::path(out) / "aggregate.json")).at("complete").get<bool>());

  const CliResult resumed = Run("sweep " + sweep + " --jobs 2 -q --out " + out);
  ASSERT_EQ(resumed.exit_code, 0) << resumed.out << resumed.err;
  EXPECT_NE(resumed.out.find("; " + std::to_string(kept) + " point"), std::string::npos)
      << resumed.out;
  EXPECT_TRUE(json::parse(ReadText(fs::path(out) / "aggregate.json")).at("complete").get<bool>());
  EXPECT_EQ(json::parse(ReadText(fs::path(out) / "metrics.json")).at("runs").size(), 16u);
}

TEST_F(SweepCli, BadInputIsExit2WithFileAndPointer) {
  const std::string bad = Write("bad.json", R"({"base": "c1-waves",
    "axes": [{"pointer": "/plant/payload_mass_kg", "values": [1, -2]}]})");
  const CliResult r = Run("sweep " + bad + " --out " + Path("out"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(bad + ":/axes/0/values/1: /plant/payload_mass_kg: must be > 0, got -2"),
            std::string::npos)
      << r.err;
  const std::string sweep = Write("small.json", kSmallSweep);
  const CliResult shard = Run("sweep " + sweep + " --shard 3/3 --out " + Path("out"));
  EXPECT_EQ(shard.exit_code, 2);
  EXPECT_NE(shard.err.find("--shard:/: expected K/N with 0 <= K < N (e.g. 0/4), got '3/3'"),
            std::string::npos)
      << shard.err;
  const CliResult merge = Run("merge " + Path("nothing") + " --out " + Path("merged"));
  EXPECT_EQ(merge.exit_code, 2);
  EXPECT_NE(merge.err.find("not a sweep output directory"), std::string::npos) << merge.err;
}

TEST_F(SweepCli, MergeOfAnIncompleteSetIsExit2UnlessAllowed) {
  const std::string sweep = Write("small.json", kSmallSweep);
  ASSERT_EQ(Run("sweep " + sweep + " -q --shard 0/3 --out " + Path("s0")).exit_code, 0);
  const CliResult r = Run("merge " + Path("s0") + " --out " + Path("m"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("4 of 6 points are missing from the inputs (p0001, p0002, p0004, p0005)"),
            std::string::npos)
      << r.err;
  const CliResult partial =
      Run("merge " + Path("s0") + " --out " + Path("m") + " --allow-incomplete");
  EXPECT_EQ(partial.exit_code, 0) << partial.err;
  EXPECT_NE(partial.out.find("2/6 points (INCOMPLETE)"), std::string::npos) << partial.out;
}

}  // namespace
