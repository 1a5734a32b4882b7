#include "results/output/folder_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <string>
#include <system_error>
#include <thread>

#include "core/error.hpp"
#include "results/output/atomic_file.hpp"

namespace cranebench {
namespace {

std::string HolderOf(int fd) {
  char buffer[32] = {};
  const ssize_t n = ::pread(fd, buffer, sizeof buffer - 1, 0);
  std::string pid(buffer, n > 0 ? static_cast<std::size_t>(n) : 0);
  while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
  return pid.empty() ? "unknown pid" : "pid " + pid;
}

// One attempt at an exclusive flock(2) on `file` (created if missing). The holder before us removes
// the file when it releases it, so a lock counts only while the name still points at the locked
// file: else the attempt is repeated on the new one. Returns the locked descriptor (>= 0), or -1
// with *held_fd the open descriptor of a file another process holds (to read its pid; the caller
// closes it, -1 when not wanted) and *error_number EWOULDBLOCK, or the OS reason of a failure.
int TryLockFile(const std::filesystem::path& file, int* error_number, int* held_fd) {
  for (;;) {
    const int fd = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (fd < 0) {
      if (errno == EINTR) continue;
      throw OutputError("cannot create output file '" + file.string() +
                        "': " + ErrnoMessage(errno));
    }
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0) {
      struct stat held {
      }, named{};
      if (::fstat(fd, &held) == 0 && ::stat(file.c_str(), &named) == 0 &&
          held.st_ino == named.st_ino && held.st_dev == named.st_dev) {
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

}  // namespace

FolderLock::FolderLock(const std::filesystem::path& folder, Mode mode,
                       const std::atomic<bool>* cancel) {
  CreateOutputDirectory(folder);
  file_ = folder / ".cranebench.lock";
  for (;;) {
    int error_number = 0, held_fd = -1;
    fd_ = TryLockFile(file_, &error_number, &held_fd);
    if (fd_ >= 0) break;
    const std::string holder = held_fd >= 0 ? HolderOf(held_fd) : "unknown pid";
    if (held_fd >= 0) ::close(held_fd);
    if (error_number != EWOULDBLOCK) {
      throw OutputError("cannot lock output folder '" + folder.string() +
                        "': " + ErrnoMessage(error_number));
    }
    if (mode == Mode::kFailIfHeld) {
      throw OutputError("output folder '" + folder.string() +
                        "' is in use by another cranebench (" + holder +
                        "): wait for it to finish, or use another --out");
    }
    if (cancel != nullptr && cancel->load()) {
      throw OutputError("interrupted while waiting for output folder '" + folder.string() +
                        "' (in use by " + holder + ")");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const std::string pid = std::to_string(static_cast<long>(::getpid())) + "\n";
  if (::ftruncate(fd_, 0) == 0) (void)::pwrite(fd_, pid.data(), pid.size(), 0);
}

FolderLock::~FolderLock() {
  if (fd_ < 0) return;
  ::unlink(file_.c_str());  // while still held: a waiter then retries on a fresh file
  ::close(fd_);
}

std::unique_ptr<PointLock> PointLock::TryAcquire(const std::filesystem::path& point_file) {
  const std::filesystem::path file = point_file.string() + ".lock";
  int error_number = 0;
  const int fd = TryLockFile(file, &error_number, nullptr);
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
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool held = ::flock(fd, LOCK_SH | LOCK_NB) != 0 && errno == EWOULDBLOCK;
  ::close(fd);
  return held;
}

PointLock::~PointLock() {
  ::unlink(file_.c_str());
  ::close(fd_);
}

}  // namespace cranebench
