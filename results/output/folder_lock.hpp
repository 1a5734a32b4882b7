// One writer per output folder: an advisory lock (flock(2)) on "<folder>/.cranebench.lock", held
// for the life of the object, with the holder's pid written in the file so that a refused process
// can name it; the file is removed on release, so a finished invocation leaves only its outputs.
// `run` and `merge` take it without waiting (a second invocation into the same folder exits 2 at
// once); a sweep takes it while it writes the files its shards share, waiting for another shard
// that holds it (the wait polls `cancel`, so SIGINT still ends it). Each sweep point is locked the
// same way while it runs (PointLock).
#pragma once

#include <atomic>
#include <filesystem>
#include <memory>

namespace cranebench {

class FolderLock {
 public:
  enum class Mode { kFailIfHeld, kWait };
  // Creates the folder if needed. Throws OutputError: "output folder 'out' is in use by another
  // cranebench (pid 1234): wait for it to finish, or use another --out", or the OS reason. With
  // kWait and `cancel` raised while waiting: OutputError "interrupted while waiting for ...".
  FolderLock(const std::filesystem::path& folder, Mode mode,
             const std::atomic<bool>* cancel = nullptr);
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  std::filesystem::path file_;
  int fd_ = -1;
};

// A sweep point being run by this process: flock(2) on "<point file>.lock", removed on release.
// Two invocations of one sweep in one folder (or shards sharing it) then never run the same point.
class PointLock {
 public:
  // Null when another process holds the point, or when its point file exists already (finished
  // meanwhile). Throws OutputError when the lock file cannot be created.
  static std::unique_ptr<PointLock> TryAcquire(const std::filesystem::path& point_file);
  // Whether a live process holds the lock of `point_file` (a sweep is running that point).
  static bool IsHeld(const std::filesystem::path& point_file);
  ~PointLock();
  PointLock(const PointLock&) = delete;
  PointLock& operator=(const PointLock&) = delete;

 private:
  PointLock(std::filesystem::path file, int fd) : file_(std::move(file)), fd_(fd) {}
  std::filesystem::path file_;
  int fd_;
};

}  // namespace cranebench
