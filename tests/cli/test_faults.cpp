// Faults that lose nothing, through the real binary (issue 8):
//   - outputs that cannot be written: a full file system (a tiny tmpfs in a private mount
//     namespace, where the machine allows it) and a file-size limit (RLIMIT_FSIZE, works for root
//     and everyone) under `run`, `sweep` and `merge`: exit 2 with the file and the OS reason, no
//     partial HDF5 or metrics file under a final name, earlier complete outputs byte-identical;
//   - SIGINT and SIGTERM in the middle of a `run` batch: exit 130, the finished runs kept (a
//     prefix of the batch, equal to the same runs done alone), the unfinished ones absent.
// Signals are sent only once the first run is visibly done (the progress line on a pseudo
// terminal), so the tests do not depend on timing; deadlines are generous and only guard hangs.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <poll.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "support/binary.hpp"
#include "support/output_files.hpp"
#include "support/sanitizers.hpp"
#include "support/scratch_dir.hpp"

namespace {

namespace fs = std::filesystem;
namespace test_support = cranebench::test_support;
using nlohmann::json;
using test_support::CliResult;
using test_support::kCranebench;
using test_support::Quote;
using test_support::ReadText;
using test_support::Spawn;
using test_support::TreeContents;
using test_support::WithoutTiming;

std::vector<std::string> Names(const std::map<std::string, std::string>& files) {
  std::vector<std::string> names;
  for (const auto& [name, content] : files) names.push_back(name);
  return names;
}

// HDF5's signature: the first 8 bytes of every HDF5 file.
bool IsHdf5(const std::string& bytes) {
  return bytes.size() > 8 && bytes.compare(0, 8, "\x89HDF\r\n\x1a\n") == 0;
}

// The checks every faulted output directory must pass: no temporary, every metrics or point file
// complete JSON, every traces.h5 a complete HDF5 file (h5dump reads it when installed).
void ExpectNothingPartial(const fs::path& dir) {
  for (const auto& [name, content] : TreeContents(dir)) {
    SCOPED_TRACE(name);
    EXPECT_EQ(name.find(".tmp"), std::string::npos) << "temporary left behind";
    if (fs::path(name).extension() == ".json") {
      EXPECT_TRUE(json::accept(content)) << "partial JSON under a final name";
    }
    if (fs::path(name).extension() == ".h5") {
      EXPECT_TRUE(IsHdf5(content));
      if (std::system("command -v h5dump > /dev/null 2>&1") == 0) {
        EXPECT_EQ(std::system(
                      ("h5dump -H " + Quote((dir / name).string()) + " > /dev/null 2>&1").c_str()),
                  0)
            << "unreadable HDF5 file under a final name";
      }
    }
  }
}

class Faults : public test_support::ScratchTest {
 protected:
  Faults() : ScratchTest(test_support::ScratchDir::Keep::kOnFailure) {}

  // `cranebench ARGS` in dir_, stdout/stderr captured in dir_/capture.
  CliResult Run(const std::string& args) {
    return test_support::RunCranebench(args, dir_ / "capture", dir_);
  }

  // `cranebench ARGS` in dir_ with every file it writes capped at `bytes` (SIGXFSZ ignored, so a
  // write past the cap fails with EFBIG "File too large"), in a child process.
  CliResult RunWithFileSizeLimit(const std::vector<std::string>& args, rlim_t bytes) {
    std::vector<std::string> all = {kCranebench};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& a : all) argv.push_back(a.data());
    argv.push_back(nullptr);
    fs::create_directories(dir_ / "capture");
    const std::string out = (dir_ / "capture" / "stdout").string();
    const std::string err = (dir_ / "capture" / "stderr").string();
    const pid_t pid = ::fork();
    if (pid == 0) {
      // Only async-signal-safe calls between fork and exec.
      if (::chdir(dir_.c_str()) != 0) ::_exit(126);
      const int o = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      const int e = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (o < 0 || e < 0 || ::dup2(o, 1) < 0 || ::dup2(e, 2) < 0) ::_exit(126);
      ::signal(SIGXFSZ, SIG_IGN);  // ignored dispositions survive exec
      rlimit limit{bytes, bytes};
      if (::setrlimit(RLIMIT_FSIZE, &limit) != 0) ::_exit(126);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
    int status = 0;
    EXPECT_EQ(::waitpid(pid, &status, 0), pid);
    return {test_support::ExitCode(status), ReadText(out), ReadText(err)};
  }

  // Runs `script` (sh) in a private mount namespace where $T is a fresh tmpfs of `kib` KiB and
  // $W is dir_. Returns false when the machine allows no such namespace or mount (no
  // CAP_SYS_ADMIN and no unprivileged user namespaces); the caller then skips.
  bool InTinyFileSystem(int kib, const std::string& script) {
    const fs::path t = dir_ / "tiny";
    fs::create_directories(t);
    const std::string probe = "unshare -m sh -c " +
                              Quote("mount -t tmpfs -o size=4k tmpfs " + Quote(t.string())) +
                              " > /dev/null 2>&1";
    std::string prefix = "unshare -m";
    if (std::system(probe.c_str()) != 0) {
      prefix = "unshare -r -m";  // unprivileged: a user namespace that maps us to root
      const std::string user_probe = "unshare -r -m sh -c " +
                                     Quote("mount -t tmpfs -o size=4k tmpfs " + Quote(t.string())) +
                                     " > /dev/null 2>&1";
      if (std::system(user_probe.c_str()) != 0) return false;
    }
    const std::string body = "set -u; T=" + Quote(t.string()) + "; W=" + Quote(dir_.string()) +
                             "; B=" + Quote(kCranebench) +
                             "; mount -t tmpfs -o size=" + std::to_string(kib) +
                             "k tmpfs \"$T\" || exit 99; cd \"$T\"; " + script +
                             "; mkdir -p \"$W/snapshot\"; cp -a \"$T/.\" \"$W/snapshot/\"";
    const int status = std::system((prefix + " sh -c " + Quote(body)).c_str());
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "script status " << status;
    return true;
  }
};

// ---------------------------------------------------------------------------------------------
// Outputs that cannot be written.

constexpr const char* kSmallRun =
    "run c1-waves --controllers passive --set /simulation/duration_s=0.1 -q --out out";
// ~8 MB of full-rate trace: more than any limit below.
constexpr const char* kBigRun =
    "run c1-waves --controllers passive,ngo-hong-smc --set /simulation/duration_s=20 "
    "--trace-every 1 -q --out out";

TEST_F(Faults, RunOnAFullFileSystemExitsTwoAndKeepsTheEarlierOutputs) {
  const bool ran = InTinyFileSystem(
      1024, "\"$B\" " + std::string(kSmallRun) +
                " > \"$W/small.out\" 2> \"$W/small.err\"; echo $? > \"$W/small.rc\"; "
                "mkdir -p \"$W/before\"; cp -a out/. \"$W/before/\"; \"$B\" " +
                kBigRun + " > \"$W/big.out\" 2> \"$W/big.err\"; echo $? > \"$W/big.rc\"");
  if (!ran) GTEST_SKIP() << "no private mount namespace with tmpfs on this machine";
  ASSERT_EQ(ReadText(dir_ / "small.rc"), "0\n") << ReadText(dir_ / "small.err");
  EXPECT_EQ(ReadText(dir_ / "big.rc"), "2\n") << ReadText(dir_ / "big.out");
  const std::string err = ReadText(dir_ / "big.err");
  EXPECT_EQ(err.rfind("cranebench: error: cannot write output file 'out/traces.h5': ", 0), 0u)
      << err;
  EXPECT_NE(err.find("No space left on device"), std::string::npos) << err;
  const auto before = TreeContents(dir_ / "before");
  EXPECT_EQ(Names(before), (std::vector<std::string>{"metrics.csv", "metrics.json", "traces.h5"}));
  EXPECT_EQ(TreeContents(dir_ / "snapshot" / "out"), before);  // byte for byte
  ExpectNothingPartial(dir_ / "snapshot");
}

TEST_F(Faults, RunPastAFileSizeLimitExitsTwoAndKeepsTheEarlierOutputs) {
  ASSERT_EQ(Run(kSmallRun).exit_code, 0);
  const auto before = TreeContents(dir_ / "out");
  ASSERT_EQ(Names(before), (std::vector<std::string>{"metrics.csv", "metrics.json", "traces.h5"}));
  std::vector<std::string> args;
  std::istringstream words(kBigRun);
  for (std::string w; words >> w;) args.push_back(w);
  const CliResult r = RunWithFileSizeLimit(args, 256 * 1024);
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_EQ(r.err.rfind("cranebench: error: cannot write output file 'out/traces.h5': ", 0), 0u)
      << r.err;
  EXPECT_NE(r.err.find("File too large"), std::string::npos) << r.err;
  EXPECT_EQ(TreeContents(dir_ / "out"), before);
  ExpectNothingPartial(dir_);
}

// 4 points × 1 controller of 3 s, with full-rate traces per point.
constexpr const char* kSweep = R"({
  "base": "c1-waves", "gains": "retuned", "set": ["/simulation/duration_s=3"],
  "controllers": ["ngo-hong-smc"],
  "axes": [{"pointer": "/plant/payload_mass_kg", "values": [0.5, 1.0, 1.5, 2.0]}]})";

TEST_F(Faults, SweepPastAFileSizeLimitExitsTwoAndLeavesOnlyCompletePoints) {
  std::ofstream(dir_ / "s.json") << kSweep;
  ASSERT_EQ(Run("sweep s.json -q --jobs 2 --out earlier").exit_code, 0);
  const auto earlier = TreeContents(dir_ / "earlier");
  const CliResult r = RunWithFileSizeLimit(
      {"sweep", "s.json", "-q", "--jobs", "2", "--trace-every", "1", "--out", "faulted"},
      128 * 1024);
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_EQ(r.err.rfind("cranebench: error: cannot write output file 'faulted/traces/p000", 0), 0u)
      << r.err;
  EXPECT_NE(r.err.find("/traces.h5': "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("File too large"), std::string::npos) << r.err;
  EXPECT_EQ(TreeContents(dir_ / "earlier"), earlier);
  ExpectNothingPartial(dir_ / "faulted");
  // A point without its traces is not finished: no point file claims it.
  for (const auto& [name, content] : TreeContents(dir_ / "faulted")) {
    if (name.rfind("points/", 0) != 0) continue;
    const std::string point = fs::path(name).stem().string();
    EXPECT_TRUE(fs::exists(dir_ / "faulted" / "traces" / point / "traces.h5")) << name;
  }
  // Without the limit, the same command resumes and completes.
  const CliResult resumed = Run("sweep s.json -q --jobs 2 --trace-every 1 --out faulted");
  EXPECT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_EQ(WithoutTiming(json::parse(ReadText(dir_ / "faulted" / "metrics.json"))),
            WithoutTiming(json::parse(earlier.at("metrics.json"))));
}

TEST_F(Faults, SweepOnAFullFileSystemExitsTwoAndKeepsTheEarlierSweep) {
  std::ofstream(dir_ / "s.json") << kSweep;
  const bool ran = InTinyFileSystem(
      512,
      "\"$B\" sweep \"$W/s.json\" -q --jobs 2 --out earlier > \"$W/a.out\" 2> \"$W/a.err\"; "
      "echo $? > \"$W/a.rc\"; mkdir -p \"$W/before\"; cp -a earlier/. \"$W/before/\"; "
      "\"$B\" sweep \"$W/s.json\" -q --jobs 2 --trace-every 1 --out faulted > \"$W/b.out\" "
      "2> \"$W/b.err\"; echo $? > \"$W/b.rc\"");
  if (!ran) GTEST_SKIP() << "no private mount namespace with tmpfs on this machine";
  ASSERT_EQ(ReadText(dir_ / "a.rc"), "0\n") << ReadText(dir_ / "a.err");
  EXPECT_EQ(ReadText(dir_ / "b.rc"), "2\n") << ReadText(dir_ / "b.out");
  const std::string err = ReadText(dir_ / "b.err");
  EXPECT_EQ(err.rfind("cranebench: error: cannot ", 0), 0u) << err;
  EXPECT_NE(err.find("No space left on device"), std::string::npos) << err;
  EXPECT_EQ(TreeContents(dir_ / "snapshot" / "earlier"), TreeContents(dir_ / "before"));
  ExpectNothingPartial(dir_ / "snapshot");
}

TEST_F(Faults, MergeOnAFullFileSystemExitsTwoAndLeavesNoPartialTraceFile) {
  std::ofstream(dir_ / "s.json") << kSweep;
  for (int k = 0; k < 2; ++k) {
    const std::string shard = std::to_string(k) + "/2";
    ASSERT_EQ(
        Run("sweep s.json -q --trace-every 1 --shard " + shard + " --out shard" + std::to_string(k))
            .exit_code,
        0);
  }
  // The shards' traces (~4 × 0.5 MB) do not fit in 1 MiB.
  const bool ran =
      InTinyFileSystem(1024,
                       "\"$B\" merge \"$W/shard0\" \"$W/shard1\" --out merged > \"$W/m.out\" 2> "
                       "\"$W/m.err\"; echo $? > \"$W/m.rc\"");
  if (!ran) GTEST_SKIP() << "no private mount namespace with tmpfs on this machine";
  EXPECT_EQ(ReadText(dir_ / "m.rc"), "2\n") << ReadText(dir_ / "m.out");
  const std::string err = ReadText(dir_ / "m.err");
  // The output the user named (below merged/points/ or merged/traces/), not the staging folder's
  // temporary name (it used to be 'merged/traces.tmp.<pid>.<n>/p0000/metrics.json').
  EXPECT_TRUE(std::regex_search(err, std::regex("^cranebench: error: cannot write output file "
                                                "'merged/(points|traces)/p000[0-3][^'.]*\\.("
                                                "json|csv|h5)': ")))
      << err;
  EXPECT_EQ(err.find(".tmp"), std::string::npos) << err;
  EXPECT_NE(err.find("No space left on device"), std::string::npos) << err;
  ExpectNothingPartial(dir_ / "snapshot");
  // Whatever trace file made it is the shard's, byte for byte.
  for (const auto& [name, content] : TreeContents(dir_ / "snapshot" / "merged")) {
    if (name.rfind("traces/", 0) != 0) continue;
    const std::string from0 = ReadText(dir_ / "shard0" / name);
    const std::string from1 = ReadText(dir_ / "shard1" / name);
    EXPECT_TRUE(content == from0 || content == from1) << name;
  }
}

// ---------------------------------------------------------------------------------------------
// SIGINT, SIGTERM and SIGHUP in the middle of a `run` batch.

// Reads from `fd` until `needle` appears, the descriptor closes, or the deadline passes.
bool ReadUntil(int fd, const std::string& needle, std::string* seen,
               std::chrono::steady_clock::time_point deadline) {
  char buf[512];
  while (std::chrono::steady_clock::now() < deadline) {
    if (seen->find(needle) != std::string::npos) return true;
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 100) <= 0) continue;
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n <= 0) return seen->find(needle) != std::string::npos;  // EIO: the child closed it
    seen->append(buf, static_cast<std::size_t>(n));
  }
  return seen->find(needle) != std::string::npos;
}

// Waits for `pid` until the deadline (which only guards a hang: then it is killed and nullopt
// returned); the wait status otherwise.
std::optional<int> WaitUntil(pid_t pid, std::chrono::steady_clock::time_point deadline) {
  int status = 0;
  pid_t waited = 0;
  while ((waited = ::waitpid(pid, &status, WNOHANG)) == 0 &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (waited != 0) return status;
  ::kill(pid, SIGKILL);
  ::waitpid(pid, &status, 0);
  return std::nullopt;
}

class Interrupt : public Faults, public ::testing::WithParamInterface<int> {
 protected:
  // The signal to the cranebench process alone once its first run is written; `isolate`: every
  // run in a worker process (--isolate), which the parent then kills.
  void ExpectTheFinishedRunsKept(int signal, bool isolate);
};

TEST_P(Interrupt, MidBatchKeepsTheFinishedRunsAndExits130) {
  ExpectTheFinishedRunsKept(GetParam(), false);
}

// Isolated, the same: the parent kills the worker of the run in flight, which is not kept.
TEST_P(Interrupt, MidIsolatedBatchKeepsTheFinishedRunsAndExits130) {
  SKIP_FORKING_TEST_UNDER_ASAN();
  ExpectTheFinishedRunsKept(GetParam(), true);
}

void Interrupt::ExpectTheFinishedRunsKept(int signal, bool isolate) {
  // 4 scenarios × 2 laws of 20 s on one job: the first run ends long before the last. The
  // integrator is pinned to a deliberately costly fixed-step one (RK4, 20 steps per sample:
  // 80 RHS evaluations, ~0.3 s per run), so the margin does not shrink when the defaults get
  // faster.
  std::vector<std::string> args = {kCranebench,
                                   "run",
                                   "c1-waves",
                                   "c2-uncertainty",
                                   "c3-initial-swing",
                                   "c4-impact",
                                   "--controllers",
                                   "ngo-hong-smc,zhu-khayati-asmc",
                                   "--set",
                                   "/simulation/duration_s=20",
                                   "--set",
                                   R"(/simulation/integrator={"method":"rk4","rk4_substeps":20})",
                                   "--jobs",
                                   "1",
                                   "--out",
                                   (dir_ / "out").string()};
  if (isolate) args.push_back("--isolate");
  constexpr std::size_t kTotal = 8;
  // stderr on a pseudo terminal: the progress line "runs k/8" shows when run k is written.
  const int master = ::posix_openpt(O_RDWR | O_NOCTTY);
  ASSERT_GE(master, 0);
  ASSERT_EQ(::grantpt(master), 0);
  ASSERT_EQ(::unlockpt(master), 0);
  const std::string slave = ::ptsname(master);
  const pid_t pid = Spawn(args, (dir_ / "stdout").string(), slave);
  ASSERT_GT(pid, 0);

  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  std::string progress;
  const bool first_done = ReadUntil(master, "runs 1/8", &progress, deadline);
  EXPECT_TRUE(first_done) << progress;
  ASSERT_EQ(::kill(pid, signal), 0);
  // Drain the terminal until the child exits; the deadline only guards a hang.
  ReadUntil(master, "\x04never", &progress, deadline);
  const std::optional<int> waited = WaitUntil(pid, deadline);
  ASSERT_TRUE(waited.has_value()) << "cranebench did not stop after the signal";
  const int status = *waited;
  ::close(master);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 130) << progress;

  const fs::path out = dir_ / "out";
  const json metrics = json::parse(ReadText(out / "metrics.json"));
  const std::size_t kept = metrics.at("runs").size();
  EXPECT_GE(kept, 1u);
  EXPECT_LT(kept, kTotal);  // it stopped before the batch would have finished
  EXPECT_NE(
      progress.find("cranebench: interrupted: " + std::to_string(kept) + " finished run(s) kept"),
      std::string::npos)
      << progress;
  // The kept runs are the first ones of the batch, complete and ok.
  const std::vector<std::pair<std::string, std::string>> order = {
      {"c1-waves", "ngo-hong-smc"},         {"c1-waves", "zhu-khayati-asmc"},
      {"c2-uncertainty", "ngo-hong-smc"},   {"c2-uncertainty", "zhu-khayati-asmc"},
      {"c3-initial-swing", "ngo-hong-smc"}, {"c3-initial-swing", "zhu-khayati-asmc"},
      {"c4-impact", "ngo-hong-smc"},        {"c4-impact", "zhu-khayati-asmc"}};
  for (std::size_t i = 0; i < kept; ++i) {
    const json& run = metrics["runs"][i];
    EXPECT_EQ(run["scenario"], order[i].first);
    EXPECT_EQ(run["controller"], order[i].second);
    EXPECT_EQ(run["status"], "ok");
    EXPECT_EQ(run["samples"], 20001);
  }
  const std::string csv = ReadText(out / "metrics.csv");
  EXPECT_EQ(static_cast<std::size_t>(std::count(csv.begin(), csv.end(), '\n')), kept + 1) << csv;
  const std::map<std::string, std::string> files = TreeContents(out);
  EXPECT_EQ(Names(files), (std::vector<std::string>{"metrics.csv", "metrics.json", "traces.h5"}));
  ExpectNothingPartial(out);
  if (std::system("command -v h5dump > /dev/null 2>&1") == 0) {
    // Exactly the kept runs' groups in the trace file.
    const std::string listing = (dir_ / "listing").string();
    ASSERT_EQ(
        std::system(
            ("h5dump -n " + Quote((out / "traces.h5").string()) + " > " + Quote(listing)).c_str()),
        0);
    const std::string text = ReadText(listing);
    for (std::size_t i = 0; i < kTotal; ++i) {
      const std::string group =
          " group      /runs/" + order[i].first + "/" + order[i].second + "\n";
      EXPECT_EQ(text.find(group) != std::string::npos, i < kept) << group << text;
    }
  }
  // The first run's metrics are those of the same run done alone.
  const CliResult alone =
      Run("run c1-waves --controllers ngo-hong-smc --set /simulation/duration_s=20 "
          R"(--set '/simulation/integrator={"method":"rk4","rk4_substeps":20}' )"
          "-q --trace-every 0 --out alone");
  ASSERT_EQ(alone.exit_code, 0) << alone.err;
  EXPECT_EQ(WithoutTiming(json::parse(ReadText(dir_ / "alone" / "metrics.json")))["runs"][0],
            WithoutTiming(metrics)["runs"][0]);
}

// SIGTERM (a batch scheduler's cancel) in the middle of a sweep, once the first point file exists
// (points pinned to RK4 with 50 steps per sample, so each takes ~0.1 s whatever the defaults):
// exit 130, the finished points kept and complete, the unfinished ones absent (no file, no
// traces), and the same command completes the sweep.
TEST_F(Faults, SigtermMidSweepKeepsFinishedPointsAndExits130) {
  std::ofstream(dir_ / "long.json") << R"({
    "base": "c1-waves", "gains": "retuned", "set": ["/simulation/duration_s=3"],
    "integrator": {"method": "rk4", "rk4_substeps": 50},
    "controllers": ["ngo-hong-smc"],
    "axes": [{"pointer": "/plant/payload_mass_kg", "linspace": [0.5, 2.0, 16]}]})";
  const fs::path out = dir_ / "out";
  const std::vector<std::string> args = {kCranebench,     "sweep", (dir_ / "long.json").string(),
                                         "--jobs",        "1",     "-q",
                                         "--trace-every", "10",    "--out",
                                         out.string()};
  const pid_t pid = Spawn(args, (dir_ / "stdout").string(), (dir_ / "stderr").string());
  ASSERT_GT(pid, 0);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (!fs::exists(out / "points" / "p0000.json") &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_EQ(::kill(pid, SIGTERM), 0);
  const std::optional<int> waited = WaitUntil(pid, deadline);
  ASSERT_TRUE(waited.has_value()) << "cranebench did not stop after SIGTERM";
  const int status = *waited;
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 130) << ReadText(dir_ / "stderr");
  EXPECT_NE(ReadText(dir_ / "stderr").find("cranebench: interrupted: "), std::string::npos)
      << ReadText(dir_ / "stderr");
  ExpectNothingPartial(out);
  std::size_t kept = 0;
  for (const auto& e : fs::directory_iterator(out / "points")) {
    const std::string point = e.path().stem().string();
    EXPECT_EQ(json::parse(ReadText(e.path())).at("runs").at(0).at("status"), "ok") << point;
    EXPECT_TRUE(fs::is_regular_file(out / "traces" / point / "traces.h5")) << point;
    ++kept;
  }
  EXPECT_GE(kept, 1u);
  EXPECT_LT(kept, 16u);  // it stopped before the sweep would have finished
  std::size_t trace_dirs = 0;
  for (const auto& e : fs::directory_iterator(out / "traces")) {
    EXPECT_TRUE(fs::exists(out / "points" / (e.path().filename().string() + ".json")))
        << "traces of an unfinished point: " << e.path();
    ++trace_dirs;
  }
  EXPECT_EQ(trace_dirs, kept);
  const CliResult resumed =
      Run("sweep long.json --jobs 2 -q --trace-every 10 --out " + Quote(out.string()));
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_NE(resumed.out.find("; " + std::to_string(kept) + " point"), std::string::npos)
      << resumed.out;
  EXPECT_EQ(json::parse(ReadText(out / "metrics.json")).at("runs").size(), 16u);
}

// Thousands of metric windows and pulses keep a run linear in them and interruptible: SIGINT in the
// middle of a 100 s run with 20,000 of each is exit 130. The deadlines only guard a hang.
TEST_F(Faults, ThousandsOfWindowsAndPulsesStayLinearAndInterruptible) {
  constexpr int kCount = 20000;
  json windows = json::array(), pulses = json::array();
  for (int i = 0; i < kCount; ++i) {
    windows.push_back(100.0 * i / kCount);
    pulses.push_back({{"start_s", 100.0 * i / kCount + 0.001},
                      {"duration_s", 0.002},
                      {"shape", i % 2 == 0 ? "half-sine" : "rectangular"},
                      {"peak_N", {1.0, -1.0, 0.0}}});
  }
  const json scenario = {{"extends", "c1-waves"},
                         {"simulation", {{"duration_s", 100}}},
                         {"disturbances", {{"payload_pulses", pulses}}},
                         {"metrics", {{"window_starts_s", windows}}}};
  std::ofstream(dir_ / "many.json") << scenario.dump();
  const pid_t pid =
      Spawn({kCranebench, "run", (dir_ / "many.json").string(), "--controllers", "proposed-asmc",
             "--jobs", "1", "--trace-every", "0", "--quiet", "--out", (dir_ / "out").string()},
            (dir_ / "stdout").string(), (dir_ / "stderr").string());
  ASSERT_GT(pid, 0);
  // The lock file appears once the command runs (its signal handlers in place); then a second
  // into the run.
  for (int i = 0; i < 6000 && !fs::exists(dir_ / "out" / ".cranebench.lock"); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::this_thread::sleep_for(std::chrono::seconds(1));
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  const std::optional<int> waited =
      WaitUntil(pid, std::chrono::steady_clock::now() + std::chrono::seconds(60));
  ASSERT_TRUE(waited.has_value()) << "cranebench did not stop within 60 s of SIGINT";
  ASSERT_TRUE(WIFEXITED(*waited)) << "killed by signal " << WTERMSIG(*waited);
  EXPECT_EQ(WEXITSTATUS(*waited), 130) << ReadText(dir_ / "stderr");
  EXPECT_NE(ReadText(dir_ / "stderr").find("interrupted"), std::string::npos)
      << ReadText(dir_ / "stderr");

  // The same windows on a 10 s run of three laws: the simulations are quick, and writing 3 ×
  // 240,000 metrics must be too (it was minutes, O(metrics²), deaf to SIGINT). Exit 0 well within
  // the deadline, which only guards that.
  const json short_run = {{"extends", "c1-waves"},
                          {"simulation", {{"duration_s", 10}}},
                          {"metrics", {{"window_starts_s", json::array()}}}};
  json windows_10s = short_run;
  for (int i = 0; i < kCount; ++i) {
    windows_10s["metrics"]["window_starts_s"].push_back(10.0 * i / kCount);
  }
  std::ofstream(dir_ / "windows.json") << windows_10s.dump();
  const pid_t quick = Spawn({kCranebench, "run", (dir_ / "windows.json").string(), "--jobs", "1",
                             "--trace-every", "0", "--quiet", "--out", (dir_ / "out2").string()},
                            (dir_ / "stdout2").string(), (dir_ / "stderr2").string());
  ASSERT_GT(quick, 0);
  const std::optional<int> done =
      WaitUntil(quick, std::chrono::steady_clock::now() + std::chrono::seconds(60));
  ASSERT_TRUE(done.has_value()) << "3 runs with 20,000 windows took more than 60 s";
  ASSERT_TRUE(WIFEXITED(*done));
  EXPECT_EQ(WEXITSTATUS(*done), 0) << ReadText(dir_ / "stderr2");
  EXPECT_EQ(
      json::parse(ReadText(dir_ / "out2" / "metrics.json")).at("runs").at(2).at("metrics").size(),
      12u * kCount + 12u);
}

INSTANTIATE_TEST_SUITE_P(Faults, Interrupt, ::testing::Values(SIGINT, SIGTERM, SIGHUP),
                         [](const ::testing::TestParamInfo<int>& param_info) {
                           return std::string(param_info.param == SIGINT    ? "SIGINT"
                                              : param_info.param == SIGTERM ? "SIGTERM"
                                                                            : "SIGHUP");
                         });

}  // namespace
