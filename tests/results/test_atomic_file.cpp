// Atomic text output: the final name holds either the previous complete file or the new one.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>

#include "core/error.hpp"
#include "results/output/atomic_file.hpp"

namespace cranebench {
namespace {

namespace fs = std::filesystem;

// A fresh directory per test, removed (after restoring write permission) at the end.
class ScratchDir {
 public:
  ScratchDir() {
    std::string pattern = (fs::temp_directory_path() / "cranebench-atomic-XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = pattern;
  }
  ~ScratchDir() {
    std::error_code ignored;
    fs::permissions(path_, fs::perms::owner_all, ignored);
    fs::remove_all(path_, ignored);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

std::set<std::string> Entries(const fs::path& directory) {
  std::set<std::string> names;
  for (const auto& entry : fs::directory_iterator(directory)) {
    names.insert(entry.path().filename().string());
  }
  return names;
}

std::string ReadAll(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// Caps the size of any file this process writes; works for root too, unlike permission bits.
// Writing past the cap fails with EFBIG once SIGXFSZ is ignored.
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    ::getrlimit(RLIMIT_FSIZE, &saved_);
    previous_handler_ = std::signal(SIGXFSZ, SIG_IGN);
    rlimit limited = saved_;
    limited.rlim_cur = bytes;
    ok_ = ::setrlimit(RLIMIT_FSIZE, &limited) == 0;
  }
  ~FileSizeLimit() {
    ::setrlimit(RLIMIT_FSIZE, &saved_);
    std::signal(SIGXFSZ, previous_handler_);
  }
  bool ok() const { return ok_; }

 private:
  rlimit saved_{};
  void (*previous_handler_)(int) = nullptr;
  bool ok_ = false;
};

std::string MessageOf(const fs::path& path, std::string_view content) {
  try {
    WriteFileAtomically(path, content);
  } catch (const OutputError& error) {
    return error.what();
  }
  return "<no OutputError>";
}

TEST(AtomicFileTest, WritesContentAndLeavesNoTemporary) {
  ScratchDir dir;
  const fs::path path = dir.path() / "metrics.json";
  WriteFileAtomically(path, "{\"ok\": true}\n");
  EXPECT_EQ(ReadAll(path), "{\"ok\": true}\n");
  EXPECT_EQ(Entries(dir.path()), std::set<std::string>{"metrics.json"});
}

TEST(AtomicFileTest, ReplacesAnEarlierFileAndWritesEmptyContent) {
  ScratchDir dir;
  const fs::path path = dir.path() / "metrics.csv";
  WriteFileAtomically(path, "a,b\n1,2\n");
  WriteFileAtomically(path, "");
  EXPECT_EQ(ReadAll(path), "");
  EXPECT_EQ(fs::file_size(path), 0u);
  EXPECT_EQ(Entries(dir.path()), std::set<std::string>{"metrics.csv"});
}

TEST(AtomicFileTest, RelativePathWritesInTheCurrentDirectory) {
  ScratchDir dir;
  const fs::path previous = fs::current_path();
  fs::current_path(dir.path());
  WriteFileAtomically("metrics.json", "{}");
  fs::current_path(previous);
  EXPECT_EQ(ReadAll(dir.path() / "metrics.json"), "{}");
  EXPECT_EQ(Entries(dir.path()), std::set<std::string>{"metrics.json"});
}

TEST(AtomicFileTest, MissingDirectoryNamesPathAndReason) {
  ScratchDir dir;
  const fs::path path = dir.path() / "no-such-dir" / "metrics.json";
  EXPECT_EQ(MessageOf(path, "x"),
            "cannot create output file '" + path.string() + "': No such file or directory");
  EXPECT_TRUE(Entries(dir.path()).empty());
}

TEST(AtomicFileTest, ParentThatIsARegularFileNamesPathAndReason) {
  ScratchDir dir;
  WriteFileAtomically(dir.path() / "plain", "not a directory");
  const fs::path path = dir.path() / "plain" / "metrics.json";
  EXPECT_EQ(MessageOf(path, "x"),
            "cannot create output file '" + path.string() + "': Not a directory");
  EXPECT_EQ(Entries(dir.path()), std::set<std::string>{"plain"});
}

TEST(AtomicFileTest, UnwritableDirectoryKeepsTheEarlierFile) {
  if (::geteuid() == 0) GTEST_SKIP() << "root ignores permission bits; see WriteFailure test";
  ScratchDir dir;
  const fs::path path = dir.path() / "metrics.json";
  WriteFileAtomically(path, "old");
  fs::permissions(dir.path(), fs::perms::owner_read | fs::perms::owner_exec);
  EXPECT_EQ(MessageOf(path, "new"),
            "cannot create output file '" + path.string() + "': Permission denied");
  fs::permissions(dir.path(), fs::perms::owner_all);
  EXPECT_EQ(ReadAll(path), "old");
  EXPECT_EQ(Entries(dir.path()), std::set<std::string>{"metrics.json"});
}

TEST(AtomicFileTest, WriteFailureRemovesTemporaryAndKeepsTheEarlierFile) {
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
  EXPECT_EQ(ReadAll(path), "old complete file");
  EXPECT_EQ(Entries(dir.path()), std::set<std::string>{"metrics.json"});
}

TEST(AtomicFileTest, RenameFailureRemovesTemporary) {
  ScratchDir dir;
  // The final name is a non-empty directory: rename(2) refuses to replace it.
  const fs::path path = dir.path() / "taken";
  fs::create_directory(path);
  WriteFileAtomically(path / "inside", "keep");
  const std::string message = MessageOf(path, "new");
  EXPECT_EQ(message.rfind("cannot write output file '" + path.string() + "': rename: ", 0), 0u)
      << message;
  EXPECT_EQ(Entries(dir.path()), std::set<std::string>{"taken"});
  EXPECT_EQ(ReadAll(path / "inside"), "keep");
}

TEST(AtomicFileTest, TemporaryIsASiblingAndIsRemovedWithoutCommit) {
  ScratchDir dir;
  const fs::path path = dir.path() / "out.h5";
  fs::path temp;
  {
    TemporaryOutputFile file(path);
    temp = file.temp_path();
    EXPECT_EQ(temp.parent_path(), path.parent_path());
    EXPECT_EQ(temp.filename().string().rfind("out.h5.tmp." + std::to_string(::getpid()) + ".", 0),
              0u)
        << temp;
    file.Write("partial");
    EXPECT_TRUE(fs::exists(temp));
    EXPECT_FALSE(fs::exists(path));
  }
  EXPECT_FALSE(fs::exists(temp));
  EXPECT_TRUE(Entries(dir.path()).empty());
}

TEST(AtomicFileTest, TwoPendingFilesForOnePathDoNotCollide) {
  ScratchDir dir;
  const fs::path path = dir.path() / "out.txt";
  TemporaryOutputFile first(path);
  TemporaryOutputFile second(path);
  EXPECT_NE(first.temp_path(), second.temp_path());
  first.Write("first");
  second.Write("second");
  first.Commit();
  second.Commit();  // last rename wins, both complete
  EXPECT_EQ(ReadAll(path), "second");
  EXPECT_EQ(Entries(dir.path()), std::set<std::string>{"out.txt"});
}

TEST(AtomicFileTest, MoveTransfersOwnershipAndCommitTwiceIsALogicError) {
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
  EXPECT_EQ(ReadAll(path), "data");
}

}  // namespace
}  // namespace cranebench
