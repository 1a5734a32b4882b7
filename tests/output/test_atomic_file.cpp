// Atomic text output: the final name holds either the previous complete file or the new one.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <set>
#include <stdexcept>
#include <string>

#include "core/error.hpp"
#include "output/atomic_file.hpp"
#include "support/errors.hpp"
#include "support/file_size_limit.hpp"
#include "support/output_files.hpp"
#include "support/scratch_dir.hpp"

namespace cranebench {
namespace {

namespace fs = std::filesystem;
using test_support::Entries;
using test_support::ErrorOf;
using test_support::FileSizeLimit;
using test_support::ReadText;
using test_support::ScratchDir;

std::string MessageOf(const fs::path& path, std::string_view content) {
  return ErrorOf<OutputError>([&] { WriteFileAtomically(path, content); });
}

TEST(AtomicFile, WritesContentAndLeavesNoTemporary) {
  ScratchDir dir;
  const fs::path path = dir.path() / "metrics.json";
  WriteFileAtomically(path, "{\"ok\": true}\n");
  EXPECT_EQ(ReadText(path), "{\"ok\": true}\n");
  EXPECT_EQ(Entries(dir.path()), std::set<std::string>{"metrics.json"});
}

TEST(AtomicFile, ReplacesAnEarlierFileAndWritesEmptyContent) {
  ScratchDir dir;
  const fs::path path = dir.path() / "metrics.csv";
  WriteFileAtomically(path, "a,b\n1,2\n");
  WriteFileAtomically(path, "");
  EXPECT_EQ(ReadText(path), "");
  EXPECT_EQ(fs::file_size(path), 0u);
  EXPECT_EQ(Entries(dir.path()), std::set<std::string>{"metrics.csv"});
}

TEST(AtomicFile, RelativePathWritesInTheCurrentDirectory) {
  ScratchDir dir;
  const fs::path previous = fs::current_path();
  fs::current_path(dir.path());
  WriteFileAtomically("metrics.json", "{}");
  fs::current_path(previous);
  EXPECT_EQ(ReadText(dir.path() / "metrics.json"), "{}");
  EXPECT_EQ(Entries(dir.path()), std::set<std::string>{"metrics.json"});
}

TEST(AtomicFile, MissingDirectoryNamesPathAndReason) {
  ScratchDir dir;
  const fs::path path = dir.path() / "no-such-dir" / "metrics.json";
  EXPECT_EQ(MessageOf(path, "x"),
            "cannot create output file '" + path.string() + "': No such file or directory");
  EXPECT_TRUE(Entries(dir.path()).empty());
}

TEST(AtomicFile, ParentThatIsARegularFileNamesPathAndReason) {
  ScratchDir dir;
  WriteFileAtomically(dir.path() / "plain", "not a directory");
  const fs::path path = dir.path() / "plain" / "metrics.json";
  EXPECT_EQ(MessageOf(path, "x"),
            "cannot create output file '" + path.string() + "': Not a directory");
  EXPECT_EQ(Entries(dir.path()), std::set<std::string>{"plain"});
}

// A dangling symbolic link on the way to an output directory is named, with its target (the OS
// says only "File exists").
TEST(AtomicFile, DanglingLinkOnTheWayToADirectoryIsNamed) {
  ScratchDir dir;
  fs::create_symlink("gone", dir.path() / "out");
  for (const fs::path& directory : {dir.path() / "out", dir.path() / "out" / "points"}) {
    SCOPED_TRACE(directory);
    EXPECT_EQ(ErrorOf<OutputError>([&] { CreateOutputDirectory(directory); }),
              "cannot create output directory '" + directory.string() + "': '" +
                  (dir.path() / "out").string() +
                  "' is a dangling symbolic link (to 'gone'): create its target, or remove the "
                  "link");
  }
  EXPECT_EQ(Entries(dir.path()), std::set<std::string>{"out"});
}

TEST(AtomicFile, UnwritableDirectoryKeepsTheEarlierFile) {
  if (::geteuid() == 0) GTEST_SKIP() << "root ignores permission bits; see WriteFailure test";
  ScratchDir dir;
  const fs::path path = dir.path() / "metrics.json";
  WriteFileAtomically(path, "old");
  fs::permissions(dir.path(), fs::perms::owner_read | fs::perms::owner_exec);
  EXPECT_EQ(MessageOf(path, "new"),
            "cannot create output file '" + path.string() + "': Permission denied");
  fs::permissions(dir.path(), fs::perms::owner_all);
  EXPECT_EQ(ReadText(path), "old");
  EXPECT_EQ(Entries(dir.path()), std::set<std::string>{"metrics.json"});
}

TEST(AtomicFile, WriteFailureRemovesTemporaryAndKeepsTheEarlierFile) {
  ScratchDir dir;
  const fs::path path = dir.path() / "metrics.json";
  WriteFileAtomically(path, "old complete file");
  std::string message;
  {
    FileSizeLimit limit(4096);
    ASSERT_TRUE(limit.ok());
    message = MessageOf(path, std::string(64 * 1024, 'x'));
  }
  EXPECT_EQ(message, "cannot write output file '" + path.string() + "': write: File too large");
  EXPECT_EQ(ReadText(path), "old complete file");
  EXPECT_EQ(Entries(dir.path()), std::set<std::string>{"metrics.json"});
}

TEST(AtomicFile, RenameFailureRemovesTemporary) {
  ScratchDir dir;
  // The final name is a non-empty directory: rename(2) refuses to replace it.
  const fs::path path = dir.path() / "taken";
  fs::create_directory(path);
  WriteFileAtomically(path / "inside", "keep");
  const std::string message = MessageOf(path, "new");
  EXPECT_EQ(message.rfind("cannot write output file '" + path.string() + "': rename: ", 0), 0u)
      << message;
  EXPECT_EQ(Entries(dir.path()), std::set<std::string>{"taken"});
  EXPECT_EQ(ReadText(path / "inside"), "keep");
}

TEST(AtomicFile, TemporaryIsASiblingAndIsRemovedWithoutCommit) {
  ScratchDir dir;
  const fs::path path = dir.path() / "out.h5";
  fs::path temp;
  {
    TemporaryOutputFile file(path);
    temp = file.temp_path();
    EXPECT_EQ(temp.parent_path(), path.parent_path());
    EXPECT_EQ(temp.filename().string().rfind(
                  "out.h5.cranebench.tmp." + std::to_string(::getpid()) + ".", 0),
              0u)
        << temp;
    file.Write("partial");
    EXPECT_TRUE(fs::exists(temp));
    EXPECT_FALSE(fs::exists(path));
  }
  EXPECT_FALSE(fs::exists(temp));
  EXPECT_TRUE(Entries(dir.path()).empty());
}

// H5File hands a duplicate of the descriptor to HDF5, which reads back what it wrote: a
// write-only descriptor made every trace file of about 40 runs fail at its commit with
// "read failed: Bad file descriptor".
TEST(AtomicFile, TheDescriptorReadsBackWhatWasWritten) {
  ScratchDir dir;
  TemporaryOutputFile file(dir.path() / "out.h5");
  file.Write("written");
  char buffer[8] = {};
  ASSERT_EQ(::pread(file.descriptor(), buffer, 7, 0), 7) << ErrnoMessage(errno);
  EXPECT_EQ(std::string(buffer), "written");
}

TEST(AtomicFile, TwoPendingFilesForOnePathDoNotCollide) {
  ScratchDir dir;
  const fs::path path = dir.path() / "out.txt";
  TemporaryOutputFile first(path);
  TemporaryOutputFile second(path);
  EXPECT_NE(first.temp_path(), second.temp_path());
  first.Write("first");
  second.Write("second");
  first.Commit();
  second.Commit();  // last rename wins, both complete
  EXPECT_EQ(ReadText(path), "second");
  EXPECT_EQ(Entries(dir.path()), std::set<std::string>{"out.txt"});
}

TEST(AtomicFile, MoveTransfersOwnershipAndCommitTwiceIsALogicError) {
  ScratchDir dir;
  const fs::path path = dir.path() / "out.txt";
  TemporaryOutputFile original(path);
  TemporaryOutputFile moved(std::move(original));
  EXPECT_TRUE(original.temp_path().empty());  // NOLINT(bugprone-use-after-move): documented state
  EXPECT_THROW(original.Commit(), std::logic_error);
  moved.Write("data");
  moved.Commit();
  EXPECT_TRUE(moved.committed());
  EXPECT_THROW(moved.Commit(), std::logic_error);
  EXPECT_THROW(moved.Write("more"), std::logic_error);
  EXPECT_EQ(ReadText(path), "data");
}

}  // namespace
}  // namespace cranebench
