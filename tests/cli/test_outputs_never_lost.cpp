// Outputs are never lost or mixed, through the real binary: one commit per invocation (an immutable
// file or a stale trace file cannot leave a mixed folder), one writer per folder (flock), stale
// temporaries of dead processes cleaned, no hang on a FIFO, everything checkable checked before the
// first run, and a regression gate that cannot be fooled.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "support/binary.hpp"
#include "support/file_size_limit.hpp"
#include "support/output_files.hpp"
#include "support/scratch_dir.hpp"

namespace {

namespace fs = std::filesystem;
using cranebench::test_support::Entries;
using cranebench::test_support::kCranebench;
using cranebench::test_support::Quote;
using cranebench::test_support::ReadText;
using cranebench::test_support::RunCranebench;
using cranebench::test_support::ScratchTest;
using cranebench::test_support::TreeContents;
using cranebench::test_support::TreeNames;
using nlohmann::json;

const std::string& kBinary = kCranebench;
const std::string kShort = " --set /simulation/duration_s=0.3 --controllers ngo-hong-smc --quiet";

struct Result {
  int exit_code = -1;
  std::string out, err;
  double seconds = 0.0;
};

class OutputsNeverLost : public ScratchTest {
 protected:
  void TearDown() override {
    for (const fs::path& p : immutable_) {
      (void)std::system(("chattr -i " + Quote(p.string()) + " 2>/dev/null").c_str());
    }
  }

  Result Run(const std::string& args) const {
    const auto start = std::chrono::steady_clock::now();
    const auto r = RunCranebench(args, dir_ / ".capture", dir_);
    return {r.exit_code, r.out, r.err,
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()};
  }

  // chattr +i, remembered for TearDown; false where the file system or the user cannot.
  bool MakeImmutable(const fs::path& p) {
    if (std::system(("chattr +i " + Quote(p.string()) + " 2>/dev/null").c_str()) != 0) return false;
    immutable_.push_back(p);
    return true;
  }

  // dir_/sweep.json: two points of one short run.
  void TwoPointSweepFile() const {
    Write("sweep.json",
          R"({ "base": "c4-impact", "controllers": ["ngo-hong-smc"],
               "set": ["/simulation/duration_s=0.2"],
               "axes": [{ "name": "m", "pointer": "/plant/payload_mass_kg", "values": [0.5, 1] }] })");
  }

  // The two-point sweep traced every 10 samples into dir_/s.
  void TracedTwoPointSweep() const {
    TwoPointSweepFile();
    ASSERT_EQ(Run("sweep sweep.json --quiet --trace-every 10 --out s").exit_code, 0);
  }

  // The two-point sweep without traces into dir_/<out>.
  void TwoPointSweep(const std::string& out) const {
    TwoPointSweepFile();
    ASSERT_EQ(Run("sweep sweep.json --quiet --out " + out).exit_code, 0);
  }

  // The pid of a process that has exited (its temporaries are stale).
  static pid_t DeadPid() {
    const pid_t dead = ::fork();
    if (dead == 0) std::_Exit(0);
    EXPECT_GT(dead, 0);
    EXPECT_EQ(::waitpid(dead, nullptr, 0), dead);
    return dead;
  }

  // A tune file of one evaluation of one short run: dir_/tune.json.
  void OneEvaluationTune() const {
    Write("tune.json", R"({
      "law": "ngo-hong-smc", "training": ["c3-initial-swing"], "gains": "retuned",
      "set": ["/simulation/duration_s=0.3"],
      "keys": {"k_smc_N": {"min": 1, "max": 400, "scale": "log", "axes": "tied", "start": 80}},
      "budget": {"evaluations": 1}})");
  }

  std::vector<fs::path> immutable_;
};

// An immutable traces.h5 (then metrics.csv): the second run cannot replace it, so it replaces
// nothing: the earlier metrics.json, metrics.csv and traces.h5 stay byte for byte, no temporary.
TEST_F(OutputsNeverLost, ImmutableOutputLeavesTheEarlierOutputsByteIdentical) {
  for (const std::string blocked : {"traces.h5", "metrics.csv"}) {
    SCOPED_TRACE(blocked);
    const fs::path out = dir_ / ("out-" + blocked);
    ASSERT_EQ(Run("run c1-waves" + kShort + " --out " + Quote(out.string())).exit_code, 0);
    const auto before = TreeContents(out);
    ASSERT_EQ(before.size(), 3u);
    if (!MakeImmutable(out / blocked)) GTEST_SKIP() << "chattr +i is not available here";
    const Result r = Run("run c3-initial-swing" + kShort + " --out " + Quote(out.string()));
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("cannot write output file '" + (out / blocked).string() + "': rename: "),
              std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find("the earlier outputs were left as they were"), std::string::npos);
    EXPECT_EQ(TreeContents(out), before);
  }
}

// --trace-every 0 writes no traces: the earlier traces.h5 goes in the same commit, so the folder
// never holds traces of another invocation beside new metrics.
TEST_F(OutputsNeverLost, NoTracesRemovesTheStaleTraceFileInTheSameCommit) {
  ASSERT_EQ(Run("run c1-waves" + kShort + " --out out").exit_code, 0);
  ASSERT_TRUE(fs::exists(dir_ / "out" / "traces.h5"));
  const Result r = Run("run c3-initial-swing" + kShort + " --trace-every 0 --out out");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::vector<std::string> names;
  for (const auto& [name, content] : TreeContents(dir_ / "out")) names.push_back(name);
  EXPECT_EQ(names, (std::vector<std::string>{"metrics.csv", "metrics.json"}));
  EXPECT_NE(ReadText(dir_ / "out" / "metrics.json").find("c3-initial-swing"), std::string::npos);
}

// A second `run` into a folder another one is writing exits 2 at once, naming the holder; the first
// finishes normally.
TEST_F(OutputsNeverLost, SecondRunIntoABusyFolderExitsTwoNamingTheHolder) {
  const pid_t first = ::fork();
  ASSERT_GE(first, 0);
  if (first == 0) {
    ::execl(kBinary.c_str(), kBinary.c_str(), "run", "harsh", "--set", "/simulation/duration_s=20",
            "--controllers", "proposed-asmc", "--quiet", "--out", (dir_ / "out").c_str(),
            static_cast<char*>(nullptr));
    std::_Exit(127);
  }
  // The lock file appears once the first holds the folder.
  for (int i = 0; i < 500 && !fs::exists(dir_ / "out" / ".cranebench.lock"); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const Result second = Run("run c1-waves" + kShort + " --out out");
  int status = 0;
  ASSERT_EQ(::waitpid(first, &status, 0), first);
  EXPECT_EQ(second.exit_code, 2) << second.err;
  EXPECT_EQ(second.err,
            "cranebench: error: output folder 'out' is in use by another cranebench (pid " +
                std::to_string(first) + "): wait for it to finish, or use another --out\n");
  EXPECT_LT(second.seconds, 5.0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  const json metrics = json::parse(ReadText(dir_ / "out" / "metrics.json"));
  ASSERT_EQ(metrics.at("runs").size(), 1u);
  EXPECT_EQ(metrics.at("runs")[0].at("scenario"), "harsh");
  EXPECT_FALSE(fs::exists(dir_ / "out" / ".cranebench.lock"));
}

// A `.cranebench.lock` that is a link (symbolic or hard) to a file of the user: every command that
// locks its folder refuses it, naming it, and leaves the file it points to as it was (it used to
// truncate it and write a pid into it).
TEST_F(OutputsNeverLost, LockFileThatIsALinkIsRefusedAndItsTargetKept) {
  TwoPointSweep("s");
  OneEvaluationTune();
  const std::map<std::string, std::string> commands = {
      {"run", "run c1-waves --set /simulation/duration_s=1 --jobs 1 --quiet --trace-every 0"},
      {"sweep", "sweep sweep.json --quiet"},
      {"merge", "merge s"},
      {"tune", "tune tune.json --jobs 1 --quiet"}};
  for (const auto& [name, command] : commands) {
    for (const bool symbolic : {true, false}) {
      SCOPED_TRACE(name + (symbolic ? " (symbolic link)" : " (hard link)"));
      Write("important.txt", "data\n");
      const std::string out = "out-" + name + (symbolic ? "-symlink" : "-hardlink");
      fs::create_directories(dir_ / out);
      if (symbolic) {
        fs::create_symlink("../important.txt", dir_ / out / ".cranebench.lock");
      } else {
        fs::create_hard_link(dir_ / "important.txt", dir_ / out / ".cranebench.lock");
      }
      const Result r = Run(command + " --out " + out);
      EXPECT_EQ(r.exit_code, 2) << r.err;
      EXPECT_EQ(r.err, "cranebench: error: cannot lock output folder '" + out + "': '" + out +
                           "/.cranebench.lock' " +
                           (symbolic ? "is a symbolic link" : "has other hard links") +
                           ", not a lock file of cranebench (it would write into it): remove it\n");
      EXPECT_EQ(ReadText(dir_ / "important.txt"), "data\n");
      EXPECT_EQ(Entries(dir_ / out), std::set<std::string>{".cranebench.lock"});
    }
  }
  // A point's lock file, the same.
  Write("important.txt", "data\n");
  fs::create_directories(dir_ / "points-link" / "points");
  fs::create_symlink("../../important.txt", dir_ / "points-link" / "points" / "p0001.json.lock");
  const Result point = Run("sweep sweep.json --quiet --jobs 1 --out points-link");
  EXPECT_EQ(point.exit_code, 2) << point.err;
  EXPECT_EQ(point.err,
            "cranebench: error: cannot lock output file 'points-link/points/p0001.json': "
            "'points-link/points/p0001.json.lock' is a symbolic link, not a lock file of "
            "cranebench (it would write into it): remove it\n");
  EXPECT_EQ(ReadText(dir_ / "important.txt"), "data\n");
  EXPECT_TRUE(fs::is_symlink(dir_ / "points-link" / "points" / "p0001.json.lock"));
}

// A tune's log that is a symbolic link is refused: the tune appends to its log and cuts a torn last
// line, and used to do both to the file the link names (here: the header written into it).
TEST_F(OutputsNeverLost, TuneLogThatIsALinkIsRefusedAndItsTargetKept) {
  OneEvaluationTune();
  Write("important.txt", "");
  fs::create_directories(dir_ / "t");
  fs::create_symlink("../important.txt", dir_ / "t" / "tune-log.jsonl");
  const Result r = Run("tune tune.json --jobs 1 --quiet --out t");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(r.err,
            "cranebench: error: cannot open output file 't/tune-log.jsonl': it is a symbolic "
            "link, not a tune log of cranebench: remove it\n");
  EXPECT_EQ(ReadText(dir_ / "important.txt"), "");
  EXPECT_EQ(Entries(dir_ / "t"), std::set<std::string>{"tune-log.jsonl"});
}

// A folder is one command's output. `run`, `sweep`, `merge` and `tune` refuse (exit 2, naming what
// the folder holds, nothing changed) a folder that holds another command's outputs, where they used
// to write beside them: a run's metrics.json beside a sweep's points, a sweep's beside a run's
// traces.h5.
TEST_F(OutputsNeverLost, AFolderHoldsOneCommandsOutputs) {
  TwoPointSweep("s");
  ASSERT_EQ(Run("run c1-waves" + kShort + " --out r").exit_code, 0);
  OneEvaluationTune();
  ASSERT_EQ(Run("tune tune.json --jobs 1 --quiet --out t").exit_code, 0);
  const std::string sweep = "a sweep's outputs (sweep.json, points/, aggregate.json)";
  const std::string run = "a run's outputs (traces.h5, metrics.json, metrics.csv)";
  const std::string tune = "a tune's outputs (tune-log.jsonl, tune.json, best-gains.json)";
  struct Case {
    std::string command, out, holds, writer;
  };
  const std::vector<Case> cases = {
      {"run c1-waves" + kShort, "s", sweep, "a run"},
      {"run c1-waves" + kShort, "t", tune, "a run"},
      {"sweep sweep.json --quiet", "r", run, "a sweep"},
      {"sweep sweep.json --quiet", "t", tune, "a sweep"},
      {"merge s", "r", run, "a merge"},
      {"merge s", "t", tune, "a merge"},
      {"tune tune.json --jobs 1 --quiet", "r", run, "a tune"},
      {"tune tune.json --jobs 1 --quiet", "s", sweep, "a tune"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.command + " --out " + c.out);
    const auto before = TreeContents(dir_ / c.out);
    const Result r = Run(c.command + " --out " + c.out);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_EQ(r.err, "cranebench: error: output folder '" + c.out + "' holds " + c.holds + ": " +
                         c.writer +
                         " does not write into another command's folder: use another --out, or "
                         "remove them\n");
    EXPECT_EQ(TreeContents(dir_ / c.out), before);
  }
  // The same command again is not another kind: each replaces or resumes its own outputs.
  EXPECT_EQ(Run("run c1-waves" + kShort + " --out r").exit_code, 0);
  EXPECT_EQ(Run("sweep sweep.json --quiet --out s").exit_code, 0);
  EXPECT_EQ(Run("merge s --out s").exit_code, 0);
  EXPECT_EQ(Run("tune tune.json --jobs 1 --quiet --out t").exit_code, 0);
}

// A sweep waits for a shard of its sweep that holds the folder, but not for a `run`: it refuses at
// once, naming the holder (it used to wait for the run, then write beside its outputs).
TEST_F(OutputsNeverLost, SweepIntoAFolderARunHoldsIsRefusedAtOnce) {
  TwoPointSweepFile();
  fs::create_directories(dir_ / "busy");
  const fs::path lock = dir_ / "busy" / ".cranebench.lock";
  const int fd = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
  const std::string holder = std::to_string(::getpid()) + " run\n";  // as a `run` writes it
  ASSERT_EQ(::write(fd, holder.data(), holder.size()), static_cast<ssize_t>(holder.size()));
  const pid_t pid =
      cranebench::test_support::Spawn({kBinary, "sweep", (dir_ / "sweep.json").string(), "--quiet",
                                       "--out", (dir_ / "busy").string()},
                                      (dir_ / "sweep.out").string(), (dir_ / "sweep.err").string());
  ASSERT_GT(pid, 0);
  int status = 0;
  pid_t waited = 0;
  for (int i = 0; i < 1000 && (waited = ::waitpid(pid, &status, WNOHANG)) == 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (waited == 0) {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, &status, 0);
    ADD_FAILURE() << "the sweep waited for the run's lock";
  }
  ::close(fd);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
  EXPECT_EQ(ReadText(dir_ / "sweep.err"),
            "cranebench: error: output folder '" + (dir_ / "busy").string() +
                "' is in use by a cranebench run (pid " + std::to_string(::getpid()) +
                "): a sweep does not write into another command's folder: use another --out\n");
  EXPECT_EQ(TreeNames(dir_ / "busy"), std::vector<std::string>{".cranebench.lock"});
}

// A dangling --out link is named as such (it used to be "File exists").
TEST_F(OutputsNeverLost, DanglingOutputLinkIsNamed) {
  fs::create_symlink("nowhere", dir_ / "out");
  const Result r = Run("run c1-waves" + kShort + " --out out");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(r.err,
            "cranebench: error: cannot create output directory 'out': 'out' is a dangling "
            "symbolic link (to 'nowhere'): create its target, or remove the link\n");
  EXPECT_TRUE(fs::is_symlink(dir_ / "out"));
  EXPECT_FALSE(fs::exists(dir_ / "nowhere"));
}

// Shards sharing one --out (no traces) each finish their points, 10 times out of 10, and a merge of
// the folder has them all.
TEST_F(OutputsNeverLost, ShardsSharingOneFolderFinishEveryPoint) {
  Write("sweep.json",
        R"({ "base": "c4-impact", "gains": "retuned", "controllers": ["ngo-hong-smc"],
             "set": ["/simulation/duration_s=0.2"],
             "axes": [{ "name": "m", "pointer": "/plant/payload_mass_kg",
                        "values": [0.5, 0.75, 1, 1.25, 1.5, 1.75] }] })");
  for (int trial = 0; trial < 10; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    const std::string out = "shared-" + std::to_string(trial);
    std::vector<pid_t> shards;
    for (int k = 0; k < 2; ++k) {
      const pid_t pid = ::fork();
      ASSERT_GE(pid, 0);
      if (pid == 0) {
        const std::string shard = std::to_string(k) + "/2";
        const fs::path file = dir_ / "sweep.json";
        const fs::path folder = dir_ / out;
        ::execl(kBinary.c_str(), kBinary.c_str(), "sweep", file.c_str(), "--shard", shard.c_str(),
                "--jobs", "1", "--quiet", "--out", folder.c_str(), static_cast<char*>(nullptr));
        std::_Exit(127);
      }
      shards.push_back(pid);
    }
    for (pid_t pid : shards) {
      int status = 0;
      ASSERT_EQ(::waitpid(pid, &status, 0), pid);
      EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
    }
    for (int p = 0; p < 6; ++p) {
      EXPECT_TRUE(fs::exists(dir_ / out / "points" / ("p000" + std::to_string(p) + ".json"))) << p;
    }
    const Result merged = Run("merge " + out + " --out " + out);
    EXPECT_EQ(merged.exit_code, 0) << merged.err;
    EXPECT_NE(merged.out.find("merged 6 of 6 points"), std::string::npos) << merged.out;
  }
}

// A FIFO without a writer (named directly, through extends, or as a ship record) is refused at
// once instead of blocking in open().
TEST_F(OutputsNeverLost, FifoWithoutWriterIsRefusedWithinOneSecond) {
  ASSERT_EQ(::mkfifo((dir_ / "fifo.json").c_str(), 0600), 0);
  Write("child.json", R"({"extends": "fifo.json"})");
  for (const std::string args :
       {"validate fifo.json", "run fifo.json --quiet --out out", "validate child.json"}) {
    SCOPED_TRACE(args);
    const Result r = Run(args);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_LT(r.seconds, 1.0);
    EXPECT_NE(r.err.find("not a regular file (a FIFO or pipe)"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("fifo.json"), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

// SIGINT before any run has finished: exit 130 and the earlier outputs exactly as they were (no
// 0-run files replacing them).
TEST_F(OutputsNeverLost, InterruptBeforeAnyRunLeavesTheEarlierOutputs) {
  ASSERT_EQ(Run("run c1-waves" + kShort + " --out out").exit_code, 0);
  const auto before = TreeContents(dir_ / "out");
  const std::string err = (dir_ / "err.txt").string();
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const int fd = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    ::dup2(fd, STDERR_FILENO);
    ::execl(kBinary.c_str(), kBinary.c_str(), "run", "harsh", "--set", "/simulation/duration_s=100",
            "--quiet", "--out", (dir_ / "out").c_str(), static_cast<char*>(nullptr));
    std::_Exit(127);
  }
  // The lock file appears once the command runs, so its signal handlers are in place (a fixed
  // delay lost that race under a sanitizer's slow start-up); the first 100 s run is far from done.
  for (int i = 0; i < 2000 && !fs::exists(dir_ / "out" / ".cranebench.lock"); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ::kill(pid, SIGINT);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 130);
  EXPECT_NE(ReadText(err).find("interrupted before any run finished: nothing written"),
            std::string::npos)
      << ReadText(err);
  EXPECT_EQ(TreeContents(dir_ / "out"), before);
}

// Temporaries of processes that no longer run (SIGKILL, a power loss) are removed by the next
// invocation in the folder, a staged folder with everything in it; those of a live process are
// left alone.
TEST_F(OutputsNeverLost, StaleTemporariesOfDeadProcessesAreRemoved) {
  fs::create_directories(dir_ / "out");
  const std::string d = std::to_string(DeadPid()), live = std::to_string(::getpid());
  for (const std::string& name :
       {"traces.h5.cranebench.tmp." + d + ".0", "metrics.json.cranebench.old." + d + ".3",
        "points.cranebench.tmp." + d + ".1/.cranebench-staging",
        "points.cranebench.tmp." + d + ".1/p0000.json", "traces.h5.cranebench.tmp." + live + ".0",
        std::string("notes.tmp.txt")}) {
    Write("out/" + name, "x");
  }
  ASSERT_EQ(Run("run c1-waves" + kShort + " --out out").exit_code, 0);
  std::vector<std::string> names;
  for (const auto& [name, content] : TreeContents(dir_ / "out")) names.push_back(name);
  EXPECT_EQ(names,
            (std::vector<std::string>{"metrics.csv", "metrics.json", "notes.tmp.txt", "traces.h5",
                                      "traces.h5.cranebench.tmp." + live + ".0"}));
}

// The user's own files and folders whose names merely look like temporaries are never removed (they
// used to be, folders recursively): only a name of exactly cranebench's form, and a folder only
// with cranebench's staging marker in it; never a link.
TEST_F(OutputsNeverLost, UserFilesThatLookLikeTemporariesAreKept) {
  const std::string d = std::to_string(DeadPid());
  Write("res/photos.tmp.3999999.summer/a.jpg", "x\n");
  Write("res/thesis.old.4000000.1", "y\n");
  Write("res/points.tmp." + d + ".0/p0000.json", "mine");
  Write("res/points.cranebench.tmp." + d + ".0/p0000.json", "mine too");  // no staging marker
  Write("res/notes.cranebench.old." + d + ".1.txt", "and this");
  Write("important.txt", "data\n");
  fs::create_symlink("../important.txt", dir_ / "res" / ("link.cranebench.tmp." + d + ".2"));
  const auto before = TreeContents(dir_ / "res");
  ASSERT_EQ(Run("run c1-waves" + kShort + " --out res").exit_code, 0);
  auto after = TreeContents(dir_ / "res");
  for (const std::string output : {"metrics.csv", "metrics.json", "traces.h5"}) {
    EXPECT_EQ(after.erase(output), 1u) << output;
  }
  EXPECT_EQ(after, before);
  EXPECT_EQ(ReadText(dir_ / "important.txt"), "data\n");
}

// A resumed sweep must trace as the first invocation did (the plan records --trace-every).
TEST_F(OutputsNeverLost, SweepResumeWithAnotherTraceEveryIsRefused) {
  TracedTwoPointSweep();
  const auto before = TreeContents(dir_ / "s");
  const Result r = Run("sweep sweep.json --quiet --trace-every 0 --out s");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("s/sweep.json:/trace_every: the output directory holds a different sweep"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(TreeContents(dir_ / "s"), before);
}

// A sweep whose Monte-Carlo draw is invalid writes nothing, so the corrected sweep can use the
// folder.
TEST_F(OutputsNeverLost, InvalidSweepPointWritesNothing) {
  Write("sweep.json",
        R"({ "base": "c4-impact", "controllers": ["ngo-hong-smc"],
             "set": ["/simulation/duration_s=0.2"],
             "axes": [{ "name": "m", "pointer": "/plant/payload_mass_kg",
                        "random": { "distribution": "normal", "mean": 0, "std": 1,
                                    "samples": 4 } }] })");
  const Result r = Run("sweep sweep.json --quiet --out s");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("/axes: point p000"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "s"));
}

// A 10^10-point grid is refused from the product of its axis lengths, before its 2 × 10^5 values
// are tried one by one (which took a minute of CPU).
TEST_F(OutputsNeverLost, HugeGridIsRefusedAtOnce) {
  Write("sweep.json",
        R"({ "base": "c4-impact", "axes": [
             { "name": "m", "pointer": "/plant/payload_mass_kg", "linspace": [0.5, 2, 100000] },
             { "name": "l", "pointer": "/plant/rope_length_m", "linspace": [0.2, 0.4, 100000] }] })");
  const Result r = Run("sweep sweep.json --quiet --out s");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "cranebench: error: sweep.json:/axes: the sweep has more than 1000000 points\n");
  EXPECT_LT(r.seconds, 10.0);
  EXPECT_FALSE(fs::exists(dir_ / "s"));
}

// ---------------------------------------------------------------------------------------------
// The regression gate

class Gate : public OutputsNeverLost {
 protected:
  static json RunEntry(const std::string& scenario, double value) {
    return {{"scenario", scenario},
            {"controller", "ngo-hong-smc"},
            {"gains", "retuned"},
            {"status", "ok"},
            {"metrics", {{"m", value}}}};
  }
  Result Check(const json& candidate, const json& baseline, const std::string& flags = "") {
    Write("candidate.json", candidate.dump());
    Write("baseline.json", baseline.dump());
    return Run("check candidate.json --baseline baseline.json" + flags);
  }
};

TEST_F(Gate, DuplicateRunInEitherFileIsBadInput) {
  const json good = {{"runs", {RunEntry("a", 1.0)}}};
  const json twice = {{"runs", {RunEntry("a", 9.0), RunEntry("a", 1.0)}}};
  const Result candidate = Check(twice, good);
  EXPECT_EQ(candidate.exit_code, 2) << candidate.out << candidate.err;
  EXPECT_NE(
      candidate.err.find("candidate.json:/runs/1: run 'a/ngo-hong-smc/retuned' appears twice"),
      std::string::npos)
      << candidate.err;
  EXPECT_EQ(Check(good, twice).exit_code, 2);
}

TEST_F(Gate, EmptyBaselineIsBadInputUnlessAllowed) {
  const Result r = Check({{"runs", {RunEntry("a", 1.0)}}}, {{"runs", json::array()}});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("baseline.json:/runs: the baseline holds no runs"), std::string::npos)
      << r.err;
  EXPECT_EQ(Check({{"runs", {RunEntry("a", 1.0)}}}, {{"runs", json::array()}}, " --allow-extra")
                .exit_code,
            0);
}

TEST_F(Gate, RunsAndMetricsInOneFileOnlyFailUnlessAllowed) {
  const json one = {{"runs", {RunEntry("a", 1.0)}}};
  const json two = {{"runs", {RunEntry("a", 1.0), RunEntry("b", 2.0)}}};
  EXPECT_EQ(Check(two, one).exit_code, 1);  // a candidate run the baseline lacks
  EXPECT_EQ(Check(two, one, " --allow-extra").exit_code, 0);
  EXPECT_EQ(Check(one, two).exit_code, 1);  // a baseline run the candidate lacks
  EXPECT_EQ(Check(one, two, " --allow-missing").exit_code, 0);
  json extra_metric = one;
  extra_metric["runs"][0]["metrics"]["new"] = 3.0;
  EXPECT_EQ(Check(extra_metric, one).exit_code, 1);
  EXPECT_EQ(Check(extra_metric, one, " --allow-extra").exit_code, 0);
  EXPECT_EQ(Check(one, extra_metric).exit_code, 1);
  EXPECT_EQ(Check(one, extra_metric, " --allow-missing").exit_code, 0);
}

TEST_F(Gate, NonNumericMetricIsBadInput) {
  json text = {{"runs", {RunEntry("a", 1.0)}}};
  text["runs"][0]["metrics"]["m"] = "50";
  const Result r = Check(text, {{"runs", {RunEntry("a", 50.0)}}});
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.err.find("candidate.json:/runs/0/metrics/m: expected a number or null, got string"),
            std::string::npos)
      << r.err;
}

// merge checks each trace file it copies: a truncated one, or a missing one, is refused unless
// --allow-incomplete, which leaves that point out.
TEST_F(OutputsNeverLost, MergeRefusesABrokenOrMissingTraceFile) {
  TracedTwoPointSweep();
  const fs::path traces = dir_ / "s" / "traces" / "p0001" / "traces.h5";
  fs::resize_file(traces, fs::file_size(traces) / 2);
  const Result truncated = Run("merge s --out m");
  EXPECT_EQ(truncated.exit_code, 2);
  EXPECT_NE(truncated.err.find(traces.lexically_relative(dir_).string() +
                               ":/: cannot open it as an HDF5 file"),
            std::string::npos)
      << truncated.err;
  EXPECT_FALSE(fs::exists(dir_ / "m"));
  fs::remove(traces);
  const Result missing = Run("merge s --out m");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("missing: point p0001 is not complete"), std::string::npos)
      << missing.err;
  const Result allowed = Run("merge s --out m --allow-incomplete");
  EXPECT_EQ(allowed.exit_code, 0) << allowed.err;
  EXPECT_TRUE(fs::exists(dir_ / "m" / "points" / "p0000.json"));
  EXPECT_FALSE(fs::exists(dir_ / "m" / "points" / "p0001.json"));
}

// A merge is one commit: points/, traces/ and the metrics files replace the earlier merge's
// together or not at all. An immutable metrics.csv, or a full disk while the metrics are written,
// leaves the earlier output byte for byte with nothing staged left behind; a merge that succeeds
// holds exactly the points it merged.
TEST_F(OutputsNeverLost, MergeReplacesTheEarlierMergeWholeOrNotAtAll) {
  TracedTwoPointSweep();
  fs::copy(dir_ / "s", dir_ / "half", fs::copy_options::recursive);
  fs::remove(dir_ / "half" / "points" / "p0001.json");
  fs::remove_all(dir_ / "half" / "traces" / "p0001");
  ASSERT_EQ(Run("merge half --out m --allow-incomplete").exit_code, 0);
  const auto before = TreeContents(dir_ / "m");
  ASSERT_EQ(before.count("points/p0000.json"), 1u);
  ASSERT_EQ(before.count("traces/p0001"), 0u);

  {
    const cranebench::test_support::FileSizeLimit cap(
        1000);  // metrics.json of two points is larger
    ASSERT_TRUE(cap.ok());
    const Result full = Run("merge s --out m");
    EXPECT_EQ(full.exit_code, 2) << full.err;
    EXPECT_NE(full.err.find("File too large"), std::string::npos) << full.err;
  }
  EXPECT_EQ(TreeContents(dir_ / "m"), before);

  if (MakeImmutable(dir_ / "m" / "metrics.csv")) {
    const Result blocked = Run("merge s --out m");
    EXPECT_EQ(blocked.exit_code, 2) << blocked.err;
    EXPECT_NE(blocked.err.find("the earlier outputs were left as they were"), std::string::npos)
        << blocked.err;
    EXPECT_EQ(TreeContents(dir_ / "m"), before);
    (void)std::system(("chattr -i " + Quote((dir_ / "m" / "metrics.csv").string())).c_str());
  }

  const Result whole = Run("merge s --out m");
  ASSERT_EQ(whole.exit_code, 0) << whole.err;
  const auto after = TreeContents(dir_ / "m");
  EXPECT_EQ(after.at("points/p0001.json"), ReadText(dir_ / "s" / "points" / "p0001.json"));
  EXPECT_EQ(after.at("traces/p0001/traces.h5"),
            ReadText(dir_ / "s" / "traces" / "p0001" / "traces.h5"));
  // Again from the half: the output is that merge alone, not the union with the earlier one.
  ASSERT_EQ(Run("merge half --out m --allow-incomplete").exit_code, 0);
  EXPECT_EQ(TreeContents(dir_ / "m"), before);
}

// A merge into a folder where a sweep is still running a point is refused, naming the point: the
// merge would otherwise swap points/ under the sweep's feet.
TEST_F(OutputsNeverLost, MergeIntoAFolderWithARunningPointIsRefused) {
  TracedTwoPointSweep();
  const fs::path point_lock = dir_ / "s" / "points" / "p0001.json.lock";
  const int fd = ::open(point_lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
  const auto before = TreeContents(dir_ / "s");
  const Result r = Run("merge s --out s");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("is in use by a sweep (point p0001 is running)"), std::string::npos)
      << r.err;
  EXPECT_EQ(TreeContents(dir_ / "s"), before);
  ::close(fd);
  EXPECT_EQ(Run("merge s --out s").exit_code, 0);
}

// A merge's output is self-contained: point and trace files that are links in a shard go in as
// files with their targets' content (they used to be copied as links, which dangle once the output
// sits at another depth or the shard is deleted; merging that output again then found points
// missing).
TEST_F(OutputsNeverLost, MergeOfLinkedFilesIsSelfContained) {
  TracedTwoPointSweep();
  const auto shard = TreeContents(dir_ / "s");
  fs::create_directories(dir_ / "linked" / "points");
  fs::copy_file(dir_ / "s" / "sweep.json", dir_ / "linked" / "sweep.json");
  for (const std::string p : {"p0000", "p0001"}) {
    fs::create_symlink("../../s/points/" + p + ".json", dir_ / "linked" / "points" / (p + ".json"));
    fs::create_directories(dir_ / "linked" / "traces" / p);
    for (const auto& e : fs::directory_iterator(dir_ / "s" / "traces" / p)) {
      fs::create_symlink("../../../s/traces/" + p + "/" + e.path().filename().string(),
                         dir_ / "linked" / "traces" / p / e.path().filename());
    }
  }
  const Result merged = Run("merge linked --out deeper/down/m");
  ASSERT_EQ(merged.exit_code, 0) << merged.err;
  fs::remove_all(dir_ / "s");
  fs::remove_all(dir_ / "linked");
  for (const auto& e : fs::recursive_directory_iterator(dir_ / "deeper" / "down" / "m")) {
    EXPECT_FALSE(e.is_symlink()) << e.path();
  }
  const auto m = TreeContents(dir_ / "deeper" / "down" / "m");
  for (const std::string name : {"points/p0000.json", "points/p0001.json", "traces/p0000/traces.h5",
                                 "traces/p0001/metrics.json"}) {
    ASSERT_EQ(m.count(name), 1u) << name;
    EXPECT_EQ(m.at(name), shard.at(name)) << name;
  }
  const Result again = Run("merge deeper/down/m --out m2");
  EXPECT_EQ(again.exit_code, 0) << again.err;
  EXPECT_NE(again.out.find("merged 2 of 2 points"), std::string::npos) << again.out;
}

}  // namespace

namespace {

// Messages that name the real source (each case once wrong in the way its comment says).
// validate takes a shipped gain set by its name, as it takes a shipped scenario.
TEST_F(OutputsNeverLost, ValidateTakesShippedNamesOfBothKinds) {
  const Result r = Run("validate retuned harsh");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.rfind("retuned: ok (gain set 'retuned')\nharsh: ok", 0), 0u) << r.out;
}

TEST_F(OutputsNeverLost, MessagesNameTheRealSource) {
  struct Case {
    std::string file, text, args, message;
  };
  const std::vector<Case> cases = {
      // A NUL in a key used to cut the message off after the pointer.
      {"nul.json", "{\"plant\": {\"a\\u0000b\": 1}}", "validate nul.json",
       "nul.json:/plant/a\\u0000b: unknown key 'a\\u0000b'"},
      // A top-level array with --set used to blame --set.
      {"array.json", "[1, 2]", "validate array.json --set /plant/payload_mass_kg=1",
       "array.json:/: expected an object, got array"},
      // "gains": "nosuch.json" named neither the scenario nor /gains.
      {"g.json", R"({"gains": "nosuch.json"})", "validate g.json",
       "g.json:/gains: cannot open gain set 'nosuch.json': No such file or directory"},
      // --gains nosuch said <input>.
      {"", "", "run c1-waves --gains nosuch --out out",
       "--gains:/: unknown gain set 'nosuch' (shipped: paper, paper-saturated, retuned)"},
      // An unknown command said "A subcommand is required".
      {"", "", "frobnicate",
       "unknown command 'frobnicate' (commands: run, sweep, merge, tune, check, validate, "
       "list, analyze, schema; see cranebench --help)"},
      // A UTF-16 file said "invalid literal".
      {"utf16.json", std::string("\xff\xfe{\0}\0", 6), "validate utf16.json",
       "utf16.json:/: not UTF-8 text: the file looks like UTF-16 (save it as UTF-8 JSON)"},
      // A gain set outside a gains/ folder was read as a scenario with no hint.
      {"mygains.json", R"({"lambda1": [1, 1]})", "validate mygains.json",
       "mygains.json:/lambda1: unknown key 'lambda1' (this looks like a gain set, not a scenario: "
       "give it with --gains, or name it in a \"gains\" member; `validate` reads a file as a gain "
       "set when it sits in a folder named gains/)"},
      // ... and `run` said nothing of it.
      {"mygains.json", R"({"lambda1": [1, 1]})", "run mygains.json --out out",
       "mygains.json:/lambda1: unknown key 'lambda1' (this looks like a gain set, not a scenario: "
       "give it with --gains, or name it in a \"gains\" member; `validate` reads a file as a gain "
       "set when it sits in a folder named gains/)"},
      // validate read an unknown bare name as a file ("cannot open file"); the list left out
      // rig-harsh (it was kept by hand).
      {"", "", "validate c1-wave",
       "c1-wave:/: unknown shipped scenario 'c1-wave' (shipped: c1-waves, c2-uncertainty, "
       "c3-initial-swing, c4-impact, harsh, rig-harsh; a file needs a '/' or a .json suffix)"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.args);
    if (!c.file.empty()) Write(c.file, c.text);
    const Result r = Run(c.args);
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.err, "cranebench: error: " + c.message + "\n");
  }
}

}  // namespace
