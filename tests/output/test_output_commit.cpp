// One commit per invocation (output/output_commit.hpp): new files and whole staged folders
// replace the earlier ones together, or every step taken is undone.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <set>
#include <string>

#include "core/error.hpp"
#include "output/atomic_file.hpp"
#include "output/output_commit.hpp"
#include "support/errors.hpp"
#include "support/output_files.hpp"
#include "support/scratch_dir.hpp"

namespace cranebench {
namespace {

namespace fs = std::filesystem;
using test_support::Entries;
using test_support::ErrorOf;
using test_support::ReadText;
using test_support::ScratchTest;

class OutputCommits : public ScratchTest {
 protected:
  // An earlier output: points/{a,b} and metrics.json.
  void EarlierOutput() const {
    Write("out/points/a.json", "old a");
    Write("out/points/b.json", "old b");
    Write("out/metrics.json", "old metrics");
  }

  // Stages points/ = {c} and a new metrics.json and commits them together.
  void CommitNewOutput() const {
    StagingFolder points(dir_ / "out" / "points");
    EXPECT_EQ(points.temp_path().parent_path(), dir_ / "out");
    Write(fs::relative(points.temp_path() / "c.json", dir_).string(), "new c");
    TemporaryOutputFile metrics(dir_ / "out" / "metrics.json");
    metrics.Write("new metrics");
    metrics.Finish();
    OutputCommit commit;
    commit.Replace(points);
    commit.Replace(metrics);
    commit.Run();
  }
};

TEST_F(OutputCommits, StagedFolderReplacesTheEarlierFolderWhole) {
  EarlierOutput();
  CommitNewOutput();
  EXPECT_EQ(Entries(dir_ / "out" / "points"), (std::set<std::string>{"c.json"}));
  EXPECT_EQ(ReadText(dir_ / "out" / "points" / "c.json"), "new c");
  EXPECT_EQ(ReadText(dir_ / "out" / "metrics.json"), "new metrics");
  EXPECT_EQ(Entries(dir_ / "out"), (std::set<std::string>{"metrics.json", "points"}));
}

TEST_F(OutputCommits, StagedFolderIsRemovedWhenNotCommitted) {
  fs::path temp;
  {
    StagingFolder points(dir_ / "out" / "points");
    temp = points.temp_path();
    Write(fs::relative(temp / "deep" / "c.json", dir_).string(), "new c");
  }
  EXPECT_FALSE(fs::exists(temp));
  EXPECT_TRUE(Entries(dir_ / "out").empty());
}

// A file in the way of a staged folder: nothing changes, before any step is taken.
TEST_F(OutputCommits, FileInTheWayOfAFolderChangesNothing) {
  Write("out/points", "a file");
  Write("out/metrics.json", "old metrics");
  EXPECT_EQ(ErrorOf<OutputError>([&] { CommitNewOutput(); }),
            "cannot write output file '" + (dir_ / "out" / "points").string() +
                "': a file is in the way of the folder (the earlier outputs were left as they "
                "were)");
  EXPECT_EQ(ReadText(dir_ / "out" / "points"), "a file");
  EXPECT_EQ(ReadText(dir_ / "out" / "metrics.json"), "old metrics");
}

// The folder is exchanged first; a file that then cannot be replaced (immutable) undoes the
// exchange: the earlier folder is back, byte for byte, and the staged one is gone with its object.
TEST_F(OutputCommits, FailureAfterTheFolderExchangeRestoresTheEarlierFolder) {
  EarlierOutput();
  const std::string metrics_path = (dir_ / "out" / "metrics.json").string();
  if (std::system(("chattr +i '" + metrics_path + "' 2>/dev/null").c_str()) != 0) {
    GTEST_SKIP() << "chattr +i is not available here";
  }
  const std::string error = ErrorOf<OutputError>([&] { CommitNewOutput(); });
  (void)std::system(("chattr -i '" + metrics_path + "'").c_str());
  EXPECT_NE(error.find("cannot write output file '" + metrics_path + "': rename: "),
            std::string::npos)
      << error;
  EXPECT_EQ(Entries(dir_ / "out" / "points"), (std::set<std::string>{"a.json", "b.json"}));
  EXPECT_EQ(ReadText(dir_ / "out" / "points" / "a.json"), "old a");
  EXPECT_EQ(ReadText(dir_ / "out" / "metrics.json"), "old metrics");
  EXPECT_EQ(Entries(dir_ / "out"), (std::set<std::string>{"metrics.json", "points"}));
}

TEST_F(OutputCommits, RemovedFolderGoesInTheSameCommit) {
  EarlierOutput();
  Write("out/traces/p0000/traces.h5", "old traces");
  TemporaryOutputFile metrics(dir_ / "out" / "metrics.json");
  metrics.Write("new metrics");
  metrics.Finish();
  OutputCommit commit;
  commit.Replace(metrics);
  commit.Remove(dir_ / "out" / "traces");
  commit.Run();
  EXPECT_EQ(Entries(dir_ / "out"), (std::set<std::string>{"metrics.json", "points"}));
}

// A staged file shares its input's bytes (a hard link on one file system); an error names the
// output the user named, not the staging folder's temporary name.
TEST_F(OutputCommits, AddedFileSharesTheBytesOfItsInputUnderTheFinalName) {
  Write("a/x.json", "content");
  StagingFolder points(dir_ / "b" / "points");
  points.AddFile(dir_ / "a" / "x.json", "x.json");
  EXPECT_EQ(ReadText(points.temp_path() / "x.json"), "content");
  EXPECT_EQ(fs::hard_link_count(dir_ / "a" / "x.json"), 2u);  // one file system here: a link
  EXPECT_EQ(ErrorOf<OutputError>([&] { points.AddFile(dir_ / "a" / "x.json", "x.json"); }),
            "cannot write output file '" + (dir_ / "b" / "points" / "x.json").string() +
                "': link from '" + (dir_ / "a" / "x.json").string() +
                "': File exists (the earlier outputs were left as they were)");
  EXPECT_EQ(ErrorOf<OutputError>([&] { points.AddFile(dir_ / "a", "a"); }),
            "cannot write output file '" + (dir_ / "b" / "points" / "a").string() + "': '" +
                (dir_ / "a").string() +
                "' is not a regular file (the earlier outputs were left as they were)");
}

// An input that is a symbolic link (relative, as a user makes one) goes in as its target's
// content: the staged file is not a link, and outlives the input.
TEST_F(OutputCommits, AddedLinkIsItsTargetsContent) {
  Write("shard/real.json", "content");
  fs::create_directories(dir_ / "links");
  fs::create_symlink("../shard/real.json", dir_ / "links" / "x.json");
  Write("shard/traces/p0000/traces.h5", "traces");
  fs::create_directories(dir_ / "links" / "traces" / "p0000");
  fs::create_symlink("../../../shard/traces/p0000/traces.h5",
                     dir_ / "links" / "traces" / "p0000" / "traces.h5");
  {
    StagingFolder points(dir_ / "out" / "deep" / "points");
    points.AddFile(dir_ / "links" / "x.json", "x.json");
    points.AddTree(dir_ / "links" / "traces" / "p0000", "p0000");
    OutputCommit commit;
    commit.Replace(points);
    commit.Run();
  }
  fs::remove_all(dir_ / "shard");
  const fs::path points = dir_ / "out" / "deep" / "points";
  EXPECT_EQ(Entries(points), (std::set<std::string>{"p0000", "x.json"}));
  EXPECT_FALSE(fs::is_symlink(points / "x.json"));
  EXPECT_EQ(ReadText(points / "x.json"), "content");
  EXPECT_FALSE(fs::is_symlink(points / "p0000" / "traces.h5"));
  EXPECT_EQ(ReadText(points / "p0000" / "traces.h5"), "traces");
}

// A staging folder a dead process left (SIGKILL between staging and commit) is removed by the next
// invocation, with everything in it; a live process's is kept, and so is a folder of that name
// without the staging marker (a user's, or one this tool did not make).
TEST_F(OutputCommits, StaleStagingFolderOfADeadProcessIsRemoved) {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ASSERT_GT(child, 0);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  const std::string dead = "points.cranebench.tmp." + std::to_string(child) + ".0";
  const std::string unmarked = "points.cranebench.tmp." + std::to_string(child) + ".1";
  const std::string live = "points.cranebench.tmp." + std::to_string(::getppid()) + ".0";
  for (const std::string& folder : {dead, live}) {
    Write("out/" + folder + "/p0000.json", "staged");
    Write("out/" + folder + "/" + kStagingMarker, "");
  }
  Write("out/" + unmarked + "/p0000.json", "not staged");
  EXPECT_EQ(RemoveStaleTemporaries(dir_ / "out"), 1);
  EXPECT_EQ(Entries(dir_ / "out"), (std::set<std::string>{live, unmarked}));
}

// A staging folder is made with its marker, and goes in place without it.
TEST_F(OutputCommits, StagingFolderIsMarkedUntilItIsInPlace) {
  StagingFolder points(dir_ / "out" / "points");
  EXPECT_EQ(Entries(points.temp_path()), (std::set<std::string>{kStagingMarker}));
  EXPECT_EQ(points.temp_path().filename().string().rfind(
                "points.cranebench.tmp." + std::to_string(::getpid()) + ".", 0),
            0u);
  Write("out/points/old.json", "old");
  OutputCommit commit;
  commit.Replace(points);
  commit.Run();
  EXPECT_TRUE(Entries(dir_ / "out" / "points").empty());
  EXPECT_EQ(Entries(dir_ / "out"), (std::set<std::string>{"points"}));
}

}  // namespace
}  // namespace cranebench
