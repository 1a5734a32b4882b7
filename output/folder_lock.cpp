#include "output/folder_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <string>
#include <system_error>
#include <thread>
#include <utility>

#include "core/error.hpp"
#include "output/atomic_file.hpp"

namespace cranebench {
namespace {

OutputKind Family(OutputKind kind) {
  return kind == OutputKind::kMerge ? OutputKind::kSweep : kind;
}

// What another process wrote into the lock file it holds: "1234 sweep".
struct Holder {
  std::string pid;   // empty: unknown (not written yet, or an older cranebench)
  std::string kind;  // empty: unknown
  std::string Describe() const { return pid.empty() ? "unknown pid" : "pid " + pid; }
};

Holder HolderOf(int fd) {
  char buffer[64] = {};
  const ssize_t n = ::pread(fd, buffer, sizeof buffer - 1, 0);
  std::string text(buffer, n > 0 ? static_cast<std::size_t>(n) : 0);
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  Holder h;
  const std::size_t space = text.find(' ');
  h.pid = text.substr(0, space);
  if (h.pid.find_first_not_of("0123456789") != std::string::npos) h.pid.clear();
  const std::string kind = space == std::string::npos ? "" : text.substr(space + 1);
  for (OutputKind k :
       {OutputKind::kRun, OutputKind::kSweep, OutputKind::kMerge, OutputKind::kTune}) {
    if (kind == OutputKindName(k)) h.kind = kind;
  }
  return h;
}

[[noreturn]] void RefuseLockFile(const std::string& what, const std::filesystem::path& file,
                                 const std::string& is) {
  throw OutputError("cannot lock " + what + ": '" + file.string() + "' " + is +
                    ", not a lock file of cranebench (it would write into it): remove it");
}

// One attempt at an exclusive flock(2) on `file` (created if missing). The holder before us removes
// the file when it releases it, so a lock counts only while the name still points at the locked
// file: else the attempt is repeated on the new one. The file is opened without following a link
// and without blocking (a FIFO), and must be a regular file with one name; else OutputError naming
// it (`what` says what it locks). Returns the locked descriptor (>= 0), or -1 with *held_fd the
// open descriptor of a file another process holds (to read its pid; the caller closes it, -1 when
// not wanted) and *error_number EWOULDBLOCK, or the OS reason of a failure.
int TryLockFile(const std::filesystem::path& file, const std::string& what, int* error_number,
                int* held_fd) {
  for (;;) {
    const int fd =
        ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK, 0666);
    if (fd < 0) {
      if (errno == EINTR) continue;
      if (errno == ELOOP) RefuseLockFile(what, file, "is a symbolic link");
      if (errno == EISDIR) RefuseLockFile(what, file, "is a directory");
      throw OutputError("cannot create output file '" + file.string() +
                        "': " + ErrnoMessage(errno));
    }
    struct stat held {};
    if (::fstat(fd, &held) != 0 || !S_ISREG(held.st_mode) || held.st_nlink != 1) {
      const bool regular = S_ISREG(held.st_mode);
      ::close(fd);
      RefuseLockFile(what, file, regular ? "has other hard links" : "is not a regular file");
    }
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0) {
      struct stat named {};
      if (::lstat(file.c_str(), &named) == 0 && held.st_ino == named.st_ino &&
          held.st_dev == named.st_dev) {
        return fd;
      }
      ::close(fd);
      continue;
    }
    *error_number = errno;
    if (*error_number == EINTR) {
      ::close(fd);
      continue;
    }
    if (held_fd != nullptr && *error_number == EWOULDBLOCK) {
      *held_fd = fd;
    } else {
      ::close(fd);
    }
    return -1;
  }
}

// The output names of each kind, and whether each is one only when the folder is not a sweep's
// (a sweep writes metrics files too).
struct KindOutputs {
  OutputKind kind;
  std::vector<std::string> names;
  std::vector<std::string> unless_sweep;
};

const std::vector<KindOutputs>& Outputs() {
  static const std::vector<KindOutputs> outputs = {
      {OutputKind::kSweep, {"sweep.json", "points", "traces", "aggregate.json"}, {}},
      {OutputKind::kTune, {"tune-log.jsonl", "tune.json", "best-gains.json"}, {}},
      {OutputKind::kRun, {"traces.h5"}, {"metrics.json", "metrics.csv"}},
  };
  return outputs;
}

std::string Article(OutputKind kind) {
  return "a " + std::string(OutputKindName(kind));
}

}  // namespace

std::string_view OutputKindName(OutputKind kind) {
  switch (kind) {
    case OutputKind::kRun:
      return "run";
    case OutputKind::kSweep:
      return "sweep";
    case OutputKind::kMerge:
      return "merge";
    case OutputKind::kTune:
      return "tune";
  }
  return "unknown";
}

ForeignOutputs FolderContents(const std::filesystem::path& folder, OutputKind kind) {
  const auto present = [&](const std::string& name, std::vector<std::string>* names) {
    struct stat st {};
    if (::lstat((folder / name).c_str(), &st) != 0) return false;
    if (names != nullptr) names->push_back(name + (S_ISDIR(st.st_mode) ? "/" : ""));
    return true;
  };
  bool sweep = false;
  for (const std::string& name : Outputs().front().names) sweep = present(name, nullptr) || sweep;
  for (const KindOutputs& k : Outputs()) {
    if (k.kind == Family(kind)) continue;
    ForeignOutputs found{k.kind, {}};
    for (const std::string& name : k.names) present(name, &found.names);
    if (!sweep) {
      for (const std::string& name : k.unless_sweep) present(name, &found.names);
    }
    if (!found.names.empty()) return found;
  }
  return {};
}

FolderLock::FolderLock(const std::filesystem::path& folder, OutputKind kind, Mode mode,
                       const std::atomic<bool>* cancel) {
  CreateOutputDirectory(folder);
  file_ = folder / ".cranebench.lock";
  const std::string ours(OutputKindName(kind));
  for (;;) {
    int error_number = 0, held_fd = -1;
    fd_ = TryLockFile(file_, "output folder '" + folder.string() + "'", &error_number, &held_fd);
    if (fd_ >= 0) break;
    const Holder holder = held_fd >= 0 ? HolderOf(held_fd) : Holder{};
    if (held_fd >= 0) ::close(held_fd);
    if (error_number != EWOULDBLOCK) {
      throw OutputError("cannot lock output folder '" + folder.string() +
                        "': " + ErrnoMessage(error_number));
    }
    // A sweep waits for the shards of its sweep and for a merge, never for another kind: that
    // folder will not be one it can write into.
    const bool other_kind =
        !holder.kind.empty() && holder.kind != ours &&
        !(Family(kind) == OutputKind::kSweep && (holder.kind == "sweep" || holder.kind == "merge"));
    if (other_kind) {
      throw OutputError("output folder '" + folder.string() + "' is in use by a cranebench " +
                        holder.kind + " (" + holder.Describe() + "): " + Article(kind) +
                        " does not write into another command's folder: use another --out");
    }
    if (mode == Mode::kFailIfHeld) {
      throw OutputError("output folder '" + folder.string() +
                        "' is in use by another cranebench (" + holder.Describe() +
                        "): wait for it to finish, or use another --out");
    }
    if (cancel != nullptr && cancel->load()) {
      throw OutputError("interrupted while waiting for output folder '" + folder.string() +
                        "' (in use by " + holder.Describe() + ")");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const std::string content = std::to_string(static_cast<long>(::getpid())) + " " + ours + "\n";
  if (::ftruncate(fd_, 0) == 0) (void)::pwrite(fd_, content.data(), content.size(), 0);
  const ForeignOutputs foreign = FolderContents(folder, kind);
  if (!foreign.names.empty()) {
    std::string names;
    for (const std::string& name : foreign.names) names += (names.empty() ? "" : ", ") + name;
    ::unlink(file_.c_str());
    ::close(std::exchange(fd_, -1));
    throw OutputError("output folder '" + folder.string() + "' holds " + Article(foreign.kind) +
                      "'s outputs (" + names + "): " + Article(kind) +
                      " does not write into another command's folder: use another --out, or "
                      "remove them");
  }
}

FolderLock::~FolderLock() {
  if (fd_ < 0) return;
  ::unlink(file_.c_str());  // while still held: a waiter then retries on a fresh file
  ::close(fd_);
}

std::unique_ptr<PointLock> PointLock::TryAcquire(const std::filesystem::path& point_file) {
  const std::filesystem::path file = point_file.string() + ".lock";
  int error_number = 0;
  const int fd =
      TryLockFile(file, "output file '" + point_file.string() + "'", &error_number, nullptr);
  if (fd < 0) {
    if (error_number == EWOULDBLOCK) return nullptr;  // held by another process
    throw OutputError("cannot lock output file '" + file.string() +
                      "': " + ErrnoMessage(error_number));
  }
  std::error_code ec;
  if (std::filesystem::exists(point_file, ec)) {  // finished while we were getting here
    ::unlink(file.c_str());
    ::close(fd);
    return nullptr;
  }
  return std::unique_ptr<PointLock>(new PointLock(file, fd));
}

bool PointLock::IsHeld(const std::filesystem::path& point_file) {
  const std::string file = point_file.string() + ".lock";
  // Never through a link, never blocking on a FIFO: only a lock file a sweep made counts.
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK);
  if (fd < 0) return false;
  struct stat st {};
  const bool held = ::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) &&
                    ::flock(fd, LOCK_SH | LOCK_NB) != 0 && errno == EWOULDBLOCK;
  ::close(fd);
  return held;
}

PointLock::~PointLock() {
  ::unlink(file_.c_str());
  ::close(fd_);
}

}  // namespace cranebench
