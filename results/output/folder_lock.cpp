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

namespace cranebench {
namespace {

std::string ErrnoMessage(int error_number) {
  return std::generic_category().message(error_number);
}

std::string HolderOf(int fd) {
  char buffer[32] = {};
  const ssize_t n = ::pread(fd, buffer, sizeof buffer - 1, 0);
  std::string pid(buffer, n > 0 ? static_cast<std::size_t>(n) : 0);
  while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
  return pid.empty() ? "unknown pid" : "pid " + pid;
}

}  // namespace

FolderLock::FolderLock(const std::filesystem::path& folder, Mode mode,
                       const std::atomic<bool>* cancel) {
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  if (ec) {
    throw OutputError("cannot create output directory '" + folder.string() + "': " + ec.message());
  }
  file_ = folder / ".cranebench.lock";
  for (;;) {
    do {
      fd_ = ::open(file_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    } while (fd_ < 0 && errno == EINTR);
    if (fd_ < 0) {
      throw OutputError("cannot create output file '" + file_.string() +
                        "': " + ErrnoMessage(errno));
    }
    if (::flock(fd_, LOCK_EX | LOCK_NB) == 0) {
      // The holder before us removes the file when it releases it: make sure ours is still the
      // one under that name, else try again on the new one.
      struct stat held {
      }, named{};
      if (::fstat(fd_, &held) == 0 && ::stat(file_.c_str(), &named) == 0 &&
          held.st_ino == named.st_ino && held.st_dev == named.st_dev) {
        break;
      }
      ::close(fd_);
      continue;
    }
    const int error_number = errno;
    if (error_number == EINTR) {
      ::close(fd_);
      continue;
    }
    const std::string holder = HolderOf(fd_);
    ::close(fd_);
    fd_ = -1;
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

}  // namespace cranebench

namespace cranebench {

std::unique_ptr<PointLock> PointLock::TryAcquire(const std::filesystem::path& point_file) {
  const std::filesystem::path file = point_file.string() + ".lock";
  for (;;) {
    const int fd = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (fd < 0) {
      if (errno == EINTR) continue;
      throw OutputError("cannot create output file '" + file.string() +
                        "': " + ErrnoMessage(errno));
    }
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      ::close(fd);
      return nullptr;  // held by another process
    }
    // The holder before us removes the file when it releases it: make sure ours is still the one
    // under that name, else try again on the new one.
    struct stat held {
    }, named{};
    if (::fstat(fd, &held) != 0 || ::stat(file.c_str(), &named) != 0 ||
        held.st_ino != named.st_ino || held.st_dev != named.st_dev) {
      ::close(fd);
      continue;
    }
    std::error_code ec;
    if (std::filesystem::exists(point_file, ec)) {  // finished while we were getting here
      ::unlink(file.c_str());
      ::close(fd);
      return nullptr;
    }
    return std::unique_ptr<PointLock>(new PointLock(file, fd));
  }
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
