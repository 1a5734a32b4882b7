// `cranebench sweep` and `cranebench merge` through the real binary: three shards run as separate
// processes and merged equal the unsharded sweep bit for bit (wall times aside), Ctrl-C keeps the
// finished points and exits 130, the same command resumes, bad input is exit 2 with its location.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "support/output_files.hpp"

extern char** environ;

namespace {

namespace fs = std::filesystem;
using cranebench::test_support::WithoutTiming;
using nlohmann::json;

struct Result {
  int exit_code;
  std::string out, err;
};

std::string Slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class SweepCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("cranebench-sweep-cli-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  Result Run(const std::string& args) {
    const std::string cmd = std::string(CRANEBENCH_BINARY) + " " + args + " > " +
                            (dir_ / "stdout").string() + " 2> " + (dir_ / "stderr").string();
    const int status = std::system(cmd.c_str());
    return {WEXITSTATUS(status), Slurp(dir_ / "stdout"), Slurp(dir_ / "stderr")};
  }
  std::string Write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
    return (dir_ / name).string();
  }
  std::string Dir(const std::string& name) const { return (dir_ / name).string(); }

  fs::path dir_;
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
  const Result all = Run("sweep " + sweep + " --jobs 2 -q --out " + Dir("all"));
  ASSERT_EQ(all.exit_code, 0) << all.out << all.err;
  EXPECT_NE(all.out.find("throughput: 12 runs (6 points) in "), std::string::npos) << all.out;
  EXPECT_NE(all.out.find(" runs/s"), std::string::npos) << all.out;
  EXPECT_NE(all.out.find("m=0.5"), std::string::npos) << all.out;

  // The three shards at once, as three processes (one job each).
  std::string shards;
  for (int k = 0; k < 3; ++k) {
    shards += std::string(CRANEBENCH_BINARY) + " sweep " + sweep + " --jobs 1 -q --shard " +
              std::to_string(k) + "/3 --out " + Dir("shard" + std::to_string(k)) + " > " +
              Dir("out" + std::to_string(k)) + " 2>&1 & ";
  }
  ASSERT_EQ(std::system(("sh -c '" + shards + "wait'").c_str()), 0);
  for (int k = 0; k < 3; ++k) {
    const json agg = json::parse(Slurp(dir_ / ("shard" + std::to_string(k)) / "aggregate.json"));
    EXPECT_EQ(agg.at("points_finished"), 2) << Slurp(dir_ / ("out" + std::to_string(k)));
    EXPECT_EQ(agg.at("shard"), std::to_string(k) + "/3");
  }
  const Result merge = Run("merge " + Dir("shard0") + " " + Dir("shard1") + " " + Dir("shard2") +
                           " --out " + Dir("merged"));
  ASSERT_EQ(merge.exit_code, 0) << merge.out << merge.err;
  EXPECT_NE(merge.out.find("merged 6 of 6 points from 3 directories"), std::string::npos)
      << merge.out;

  const fs::path a = dir_ / "all", m = dir_ / "merged";
  EXPECT_EQ(Slurp(m / "aggregate.json"), Slurp(a / "aggregate.json"));
  EXPECT_EQ(Slurp(m / "metrics.csv"), Slurp(a / "metrics.csv"));
  EXPECT_EQ(Slurp(m / "sweep.json"), Slurp(a / "sweep.json"));
  const json metrics_all = json::parse(Slurp(a / "metrics.json"));
  EXPECT_EQ(WithoutTiming(json::parse(Slurp(m / "metrics.json"))), WithoutTiming(metrics_all));
  EXPECT_EQ(metrics_all.at("runs").size(), 12u);
  for (const auto& e : fs::directory_iterator(a / "points")) {
    EXPECT_EQ(WithoutTiming(json::parse(Slurp(m / "points" / e.path().filename()))),
              WithoutTiming(json::parse(Slurp(e.path()))))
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
  const std::string out = Dir("out");
  const std::vector<std::string> args = {CRANEBENCH_BINARY, "sweep", sweep, "--jobs", "1", "-q",
                                         "--out",           out};
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, Dir("stdout").c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  posix_spawn_file_actions_addopen(&actions, 2, Dir("stderr").c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  pid_t pid = 0;
  ASSERT_EQ(posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&actions);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!fs::exists(fs::path(out) / "points" / "p0000.json") &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 130) << Slurp(dir_ / "stderr");
  EXPECT_NE(Slurp(dir_ / "stderr").find("cranebench: interrupted: "), std::string::npos)
      << Slurp(dir_ / "stderr");

  std::size_t kept = 0;
  for (const auto& e : fs::directory_iterator(fs::path(out) / "points")) {
    EXPECT_EQ(e.path().extension(), ".json") << e.path();  // no temporaries left behind
    EXPECT_TRUE(json::accept(Slurp(e.path()))) << e.path();
    ++kept;
  }
  EXPECT_GE(kept, 1u);
  EXPECT_LT(kept, 16u);
  EXPECT_FALSE(json::parse(Slurp(fs::path(out) / "aggregate.json")).at("complete").get<bool>());

  const Result resumed = Run("sweep " + sweep + " --jobs 2 -q --out " + out);
  ASSERT_EQ(resumed.exit_code, 0) << resumed.out << resumed.err;
  EXPECT_NE(resumed.out.find("; " + std::to_string(kept) + " point"), std::string::npos)
      << resumed.out;
  EXPECT_TRUE(json::parse(Slurp(fs::path(out) / "aggregate.json")).at("complete").get<bool>());
  EXPECT_EQ(json::parse(Slurp(fs::path(out) / "metrics.json")).at("runs").size(), 16u);
}

TEST_F(SweepCli, BadInputIsExit2WithFileAndPointer) {
  const std::string bad = Write("bad.json", R"({"base": "c1-waves",
    "axes": [{"pointer": "/plant/payload_mass_kg", "values": [1, -2]}]})");
  const Result r = Run("sweep " + bad + " --out " + Dir("out"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(bad + ":/axes/0/values/1: /plant/payload_mass_kg: must be > 0, got -2"),
            std::string::npos)
      << r.err;
  const std::string sweep = Write("small.json", kSmallSweep);
  const Result shard = Run("sweep " + sweep + " --shard 3/3 --out " + Dir("out"));
  EXPECT_EQ(shard.exit_code, 2);
  EXPECT_NE(shard.err.find("--shard:/: expected K/N with 0 <= K < N (e.g. 0/4), got '3/3'"),
            std::string::npos)
      << shard.err;
  const Result merge = Run("merge " + Dir("nothing") + " --out " + Dir("merged"));
  EXPECT_EQ(merge.exit_code, 2);
  EXPECT_NE(merge.err.find("not a sweep output directory"), std::string::npos) << merge.err;
}

TEST_F(SweepCli, MergeOfAnIncompleteSetIsExit2UnlessAllowed) {
  const std::string sweep = Write("small.json", kSmallSweep);
  ASSERT_EQ(Run("sweep " + sweep + " -q --shard 0/3 --out " + Dir("s0")).exit_code, 0);
  const Result r = Run("merge " + Dir("s0") + " --out " + Dir("m"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("4 of 6 points are missing from the inputs (p0001, p0002, p0004, p0005)"),
            std::string::npos)
      << r.err;
  const Result partial = Run("merge " + Dir("s0") + " --out " + Dir("m") + " --allow-incomplete");
  EXPECT_EQ(partial.exit_code, 0) << partial.err;
  EXPECT_NE(partial.out.find("2/6 points (INCOMPLETE)"), std::string::npos) << partial.out;
}

}  // namespace
