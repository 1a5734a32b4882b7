#include "output/output_commit.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstdio>
#include <set>
#include <string>
#include <string_view>
#include <system_error>

#include "core/error.hpp"

namespace cranebench {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void Fail(const fs::path& path, const std::string& reason) {
  throw OutputError("cannot write output file '" + path.string() + "': " + reason +
                    " (the earlier outputs were left as they were)");
}

fs::path AsideName(const fs::path& final_path) {
  return TemporarySibling(final_path, "old");
}

// A step of the commit and how to undo it.
struct Step {
  enum Kind { kExchanged, kRenamed, kMovedAside, kTwoRenames } kind;
  fs::path from, to;  // kExchanged: temp, final; kRenamed: temp -> final; kMovedAside: final ->
                      // aside; kTwoRenames: final -> aside (to undo: aside -> final), temp -> final
  fs::path aside;
  fs::path marked;  // the earlier folder, moved under a temporary name and marked (empty: none)
};

bool Exists(const fs::path& path, struct stat* st) {
  return ::lstat(path.c_str(), st) == 0;
}

// Marks a folder under a temporary name as this tool's, for RemoveStaleTemporaries. False (errno
// set) when it is not a folder or the marker cannot be made.
bool MarkTemporaryFolder(const fs::path& path) {
  struct stat st {};
  if (!Exists(path, &st) || !S_ISDIR(st.st_mode)) {
    errno = ENOTDIR;
    return false;
  }
  const int fd =
      ::open((path / kStagingMarker).c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0) return false;
  ::close(fd);
  return true;
}

// Before a folder goes under a final name: 0 or the errno.
int UnmarkTemporaryFolder(const fs::path& path) {
  if (::unlink((path / kStagingMarker).c_str()) == 0 || errno == ENOENT) return 0;
  return errno;
}

}  // namespace

void RequireReplaceable(const fs::path& final_path) {
  struct stat st {};
  if (Exists(final_path, &st) && !S_ISREG(st.st_mode)) {
    Fail(final_path, "a directory or other non-file is in the way");
  }
}

StagingFolder::StagingFolder(fs::path final_path)
    : final_path_(std::move(final_path)), temp_path_(TemporarySibling(final_path_, "tmp")) {
  CreateOutputDirectory(final_path_.parent_path().empty() ? "." : final_path_.parent_path());
  std::error_code ec;
  if (!fs::create_directory(temp_path_, ec)) {
    throw OutputError("cannot create output directory '" + final_path_.string() +
                      "': " + (ec ? ec.message() : "its temporary name exists"));
  }
  if (!MarkTemporaryFolder(temp_path_)) {
    const int error_number = errno;
    fs::remove_all(temp_path_, ec);
    throw OutputError("cannot create output directory '" + final_path_.string() +
                      "': " + ErrnoMessage(error_number));
  }
}

StagingFolder::~StagingFolder() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(temp_path_, ec);
}

void StagingFolder::AddFile(const fs::path& from, const fs::path& relative) {
  const fs::path to = temp_path_ / relative, shown = final_path_ / relative;
  std::error_code ec;
  if (relative.has_parent_path()) fs::create_directories(to.parent_path(), ec);
  if (ec) Fail(shown, ec.message());
  // Opened through a link, if it is one: the output gets the content, never the link.
  const int in = ::open(from.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (in < 0) Fail(shown, "cannot read '" + from.string() + "': " + ErrnoMessage(errno));
  struct stat source {};
  if (::fstat(in, &source) != 0 || !S_ISREG(source.st_mode)) {
    ::close(in);
    Fail(shown, "'" + from.string() + "' is not a regular file");
  }
  // link(2) would link a symbolic link itself; AT_SYMLINK_FOLLOW links the file it names.
  if (::linkat(AT_FDCWD, from.c_str(), AT_FDCWD, to.c_str(), AT_SYMLINK_FOLLOW) == 0) {
    struct stat linked {};
    if (::lstat(to.c_str(), &linked) == 0 && linked.st_ino == source.st_ino &&
        linked.st_dev == source.st_dev) {
      ::close(in);
      return;
    }
    ::unlink(to.c_str());  // `from` was replaced between open and link: copy what was opened
  } else {
    const int link_error = errno;
    if (link_error != EXDEV && link_error != EPERM && link_error != EMLINK &&
        link_error != ENOTSUP) {
      ::close(in);
      Fail(shown, "link from '" + from.string() + "': " + ErrnoMessage(link_error));
    }
  }
  const int out = ::open(to.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (out < 0) {
    const int error_number = errno;
    ::close(in);
    Fail(shown, ErrnoMessage(error_number));
  }
  std::string failure;
  char buffer[1 << 16];
  for (;;) {
    const ssize_t n = ::read(in, buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) failure = "cannot read '" + from.string() + "': " + ErrnoMessage(errno);
    if (n <= 0) break;
    if (const int e = WriteAll(out, {buffer, static_cast<std::size_t>(n)}); e != 0) {
      failure = "write: " + ErrnoMessage(e);
      break;
    }
  }
  if (failure.empty() && ::fsync(out) != 0) failure = "fsync: " + ErrnoMessage(errno);
  if (::close(out) != 0 && failure.empty() && errno != EINTR) {
    failure = "close: " + ErrnoMessage(errno);
  }
  ::close(in);
  if (!failure.empty()) {
    ::unlink(to.c_str());
    Fail(shown, failure);
  }
}

void StagingFolder::AddTree(const fs::path& from, const fs::path& relative) {
  const fs::path shown = final_path_ / relative;
  std::error_code ec;
  fs::create_directories(temp_path_ / relative, ec);
  if (ec) Fail(shown, ec.message());
  for (fs::recursive_directory_iterator it(from, ec), end; !ec && it != end; it.increment(ec)) {
    const fs::path inside = relative / it->path().lexically_relative(from);
    std::error_code type_error;
    if (it->is_directory(type_error) && !it->is_symlink(type_error)) {
      fs::create_directories(temp_path_ / inside, type_error);
      if (type_error) Fail(final_path_ / inside, type_error.message());
    } else if (it->is_regular_file(type_error)) {  // a link to a file too: its content
      AddFile(it->path(), inside);
    }
  }
  if (ec) Fail(shown, "cannot read '" + from.string() + "': " + ec.message());
}

void OutputCommit::Replace(TemporaryOutputFile& file) {
  files_.push_back(&file);
}

void OutputCommit::Replace(StagingFolder& folder) {
  folders_.push_back(&folder);
}

void OutputCommit::Remove(fs::path earlier_output) {
  removals_.push_back(std::move(earlier_output));
}

void OutputCommit::Run() {
  // 1. Every final name is free or a regular file.
  for (TemporaryOutputFile* f : files_) RequireReplaceable(f->final_path());
  for (StagingFolder* f : folders_) {
    struct stat st {};
    if (Exists(f->final_path(), &st) && !S_ISDIR(st.st_mode)) {
      Fail(f->final_path(), "a file is in the way of the folder");
    }
  }
  for (const fs::path& r : removals_) {
    struct stat st {};
    if (Exists(r, &st) && !S_ISREG(st.st_mode) && !S_ISDIR(st.st_mode)) {
      Fail(r, "neither a file nor a folder");
    }
  }
  std::vector<Step> done;
  const auto undo = [&] {
    for (auto it = done.rbegin(); it != done.rend(); ++it) {
      if (!it->marked.empty()) (void)UnmarkTemporaryFolder(it->marked);
      switch (it->kind) {
        case Step::kExchanged:
          (void)::renameat2(AT_FDCWD, it->from.c_str(), AT_FDCWD, it->to.c_str(), RENAME_EXCHANGE);
          break;
        case Step::kRenamed:
          (void)::rename(it->to.c_str(), it->from.c_str());
          break;
        case Step::kMovedAside:
          (void)::rename(it->to.c_str(), it->from.c_str());
          break;
        case Step::kTwoRenames:
          (void)::rename(it->to.c_str(), it->from.c_str());
          (void)::rename(it->aside.c_str(), it->to.c_str());
          break;
      }
    }
  };
  try {
    // 2. Earlier outputs this invocation does not write.
    for (const fs::path& r : removals_) {
      struct stat st {};
      if (!Exists(r, &st)) continue;
      const fs::path aside = AsideName(r);
      if (::rename(r.c_str(), aside.c_str()) != 0) Fail(r, "rename: " + ErrnoMessage(errno));
      done.push_back({Step::kMovedAside, r, aside, {}, {}});
      if (MarkTemporaryFolder(aside)) done.back().marked = aside;
    }
    // 3. The new files and folders.
    const auto put_in_place = [&](const fs::path& temp, const fs::path& final_path) {
      struct stat st {};
      if (!Exists(final_path, &st)) {
        if (::rename(temp.c_str(), final_path.c_str()) != 0) {
          Fail(final_path, "rename: " + ErrnoMessage(errno));
        }
        done.push_back({Step::kRenamed, temp, final_path, {}, {}});
        return;
      }
      if (::renameat2(AT_FDCWD, temp.c_str(), AT_FDCWD, final_path.c_str(), RENAME_EXCHANGE) == 0) {
        done.push_back({Step::kExchanged, temp, final_path, {}, {}});
        if (MarkTemporaryFolder(temp)) done.back().marked = temp;  // the earlier one, now there
        return;
      }
      const int exchange_error = errno;
      if (exchange_error != EINVAL && exchange_error != ENOSYS && exchange_error != ENOTSUP) {
        Fail(final_path, "rename: " + ErrnoMessage(exchange_error));
      }
      // No RENAME_EXCHANGE here: the earlier one aside, then the new one in place.
      const fs::path aside = AsideName(final_path);
      if (::rename(final_path.c_str(), aside.c_str()) != 0) {
        Fail(final_path, "rename: " + ErrnoMessage(errno));
      }
      if (::rename(temp.c_str(), final_path.c_str()) != 0) {
        const int e = errno;
        (void)::rename(aside.c_str(), final_path.c_str());
        Fail(final_path, "rename: " + ErrnoMessage(e));
      }
      done.push_back({Step::kTwoRenames, temp, final_path, aside, {}});
      if (MarkTemporaryFolder(aside)) done.back().marked = aside;
    };
    for (StagingFolder* f : folders_) {
      if (const int e = UnmarkTemporaryFolder(f->temp_path()); e != 0) {
        Fail(f->final_path(), "cannot remove the staging marker: " + ErrnoMessage(e));
      }
      put_in_place(f->temp_path(), f->final_path());
    }
    for (TemporaryOutputFile* f : files_) put_in_place(f->temp_path(), f->final_path());
  } catch (...) {
    undo();
    throw;
  }
  // 4. Durable, then the earlier files go.
  std::set<fs::path> folders;
  for (TemporaryOutputFile* f : files_) folders.insert(f->final_path().parent_path());
  for (StagingFolder* f : folders_) folders.insert(f->final_path().parent_path());
  for (const fs::path& r : removals_) folders.insert(r.parent_path());
  for (const fs::path& folder : folders) (void)FsyncDirectory(folder);
  for (TemporaryOutputFile* f : files_) f->MarkCommitted();
  for (StagingFolder* f : folders_) f->MarkCommitted();
  std::error_code ec;
  for (const Step& s : done) {
    if (s.kind == Step::kExchanged) fs::remove_all(s.from, ec);  // the earlier one, now there
    if (s.kind == Step::kMovedAside) fs::remove_all(s.to, ec);
    if (s.kind == Step::kTwoRenames) fs::remove_all(s.aside, ec);
  }
}

namespace {

// Whether `name` is "<name>.cranebench.<tmp|old>.<pid>.<n>" (TemporarySibling), and its pid.
bool ParseTemporaryName(std::string_view name, long* pid) {
  for (std::string_view tag : {".cranebench.tmp.", ".cranebench.old."}) {
    const std::size_t marker = name.rfind(tag);
    if (marker == std::string_view::npos || marker == 0) continue;
    const std::string_view rest = name.substr(marker + tag.size());
    const std::size_t dot = rest.find('.');
    if (dot == std::string_view::npos || dot == 0 || dot + 1 == rest.size()) return false;
    const std::string_view counter = rest.substr(dot + 1);
    if (counter.find_first_not_of("0123456789") != std::string_view::npos) return false;
    const auto [end, error] = std::from_chars(rest.data(), rest.data() + dot, *pid);
    return error == std::errc() && end == rest.data() + dot && *pid > 0;
  }
  return false;
}

}  // namespace

int RemoveStaleTemporaries(const fs::path& folder) {
  int removed = 0;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    long pid = 0;
    if (!ParseTemporaryName(entry.path().filename().string(), &pid)) continue;
    if (pid == static_cast<long>(::getpid())) continue;
    if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;  // still running
    struct stat st {};
    if (!Exists(entry.path(), &st) || st.st_uid != ::geteuid()) continue;
    if (S_ISREG(st.st_mode)) {
      if (::unlink(entry.path().c_str()) == 0) ++removed;
      continue;
    }
    struct stat marker {};
    if (!S_ISDIR(st.st_mode) || !Exists(entry.path() / kStagingMarker, &marker) ||
        !S_ISREG(marker.st_mode)) {
      continue;  // not a folder this tool staged or moved aside
    }
    std::error_code remove_error;
    if (fs::remove_all(entry.path(), remove_error) > 0 && !remove_error) ++removed;
  }
  return removed;
}

}  // namespace cranebench
