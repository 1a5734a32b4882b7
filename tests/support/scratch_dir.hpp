// A scratch directory per test: created fresh below fs::temp_directory_path() ($TMPDIR), named
// after the process and the running test (cranebench-<pid>-<Suite>.<Test>-XXXXXX, unique even for
// two in one test), and removed with everything in it at the end (write permission restored
// first). Set CRANEBENCH_KEEP_TEST_DIRS=1 to keep every one (its path is printed on stderr).
//
//   ScratchDir dir;                                  // or a fixture derived from ScratchTest
//   const std::string scenario = dir.Write("s.json", R"({"extends": "c1-waves"})");
//   LoadScenario(dir.Path("s.json"));  RunBatch(..., dir / "out");
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>

namespace cranebench::test_support {

class ScratchDir {
 public:
  // kOnFailure keeps the directory when the running test has failed (for a look at what the
  // binary wrote); kNever removes it whatever happened (unless CRANEBENCH_KEEP_TEST_DIRS is set).
  enum class Keep { kNever, kOnFailure };

  explicit ScratchDir(Keep keep = Keep::kNever) : keep_(keep) {
    std::string pattern =
        (std::filesystem::temp_directory_path() /
         ("cranebench-" + std::to_string(::getpid()) + "-" + TestName() + "-XXXXXX"))
            .string();
    if (::mkdtemp(pattern.data()) == nullptr) {
      throw std::runtime_error("mkdtemp failed for " + pattern);
    }
    path_ = pattern;
  }
  ~ScratchDir() {
    if (KeepRequested() || (keep_ == Keep::kOnFailure && ::testing::Test::HasFailure())) {
      std::fprintf(stderr, "kept scratch directory %s\n", path_.c_str());
      return;
    }
    Remove();
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  std::string string() const { return path_.string(); }

  // The path of `name` (a relative path) inside the directory.
  std::string Path(std::string_view name) const { return (path_ / name).string(); }

  // Writes `text` (bytes as they are) to `name`, creating the folders on the way; returns Path.
  std::string Write(std::string_view name, std::string_view text) const {
    const std::filesystem::path file = path_ / name;
    std::filesystem::create_directories(file.parent_path());
    std::ofstream out(file, std::ios::binary);
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    if (!out) throw std::runtime_error("cannot write " + file.string());
    return file.string();
  }

  // Empties the directory (it stays, under the same name).
  void Clear() const {
    Remove();
    std::filesystem::create_directories(path_);
  }

 private:
  static bool KeepRequested() {
    const char* keep = std::getenv("CRANEBENCH_KEEP_TEST_DIRS");
    return keep != nullptr && *keep != '\0' && std::string_view(keep) != "0";
  }

  // "Suite.Test" of the running test (parameters' '/' made '_'), "no-test" outside one.
  static std::string TestName() {
    const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name =
        info == nullptr ? "no-test" : std::string(info->test_suite_name()) + "." + info->name();
    for (char& c : name) {
      if (c == '/' || c == ' ') c = '_';
    }
    return name.substr(0, 120);  // well under NAME_MAX with the prefix and suffix
  }

  // Removes everything, after giving the owner back the permissions a test may have taken away.
  void Remove() const {
    namespace fs = std::filesystem;
    std::error_code ignored;
    fs::permissions(path_, fs::perms::owner_all, fs::perm_options::add, ignored);
    for (auto it = fs::recursive_directory_iterator(path_, ignored);
         it != fs::recursive_directory_iterator(); it.increment(ignored)) {
      if (it->is_directory(ignored) && !it->is_symlink(ignored)) {
        fs::permissions(it->path(), fs::perms::owner_all, fs::perm_options::add, ignored);
      }
    }
    fs::remove_all(path_, ignored);
  }

  Keep keep_;
  std::filesystem::path path_;
};

inline std::filesystem::path operator/(const ScratchDir& dir, const std::filesystem::path& name) {
  return dir.path() / name;
}

// A fixture with its own scratch directory: dir_ (the path), Write and Path as in ScratchDir.
class ScratchTest : public ::testing::Test {
 protected:
  explicit ScratchTest(ScratchDir::Keep keep = ScratchDir::Keep::kNever) : scratch_(keep) {}

  std::string Write(std::string_view name, std::string_view text) const {
    return scratch_.Write(name, text);
  }
  std::string Path(std::string_view name) const { return scratch_.Path(name); }

  ScratchDir scratch_;
  const std::filesystem::path& dir_ = scratch_.path();
};

}  // namespace cranebench::test_support
