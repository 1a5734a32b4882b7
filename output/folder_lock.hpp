// One writer per output folder, and one command's outputs per folder.
//
// An advisory lock (flock(2)) on "<folder>/.cranebench.lock", held for the life of the object, with
// the holder's pid and kind of output written in the file so that a refused process can name it;
// the file is removed on release, so a finished invocation leaves only its outputs. `run`, `merge`
// and `tune` take it without waiting (a second invocation into the same folder exits 2 at once); a
// sweep takes it while it writes the files its shards share, waiting for another shard (or a
// merge) that holds it (the wait polls `cancel`, so SIGINT still ends it), but not for a `run` or
// a `tune`. Each sweep point is locked the same way while it runs (PointLock).
//
// A lock file is opened without following a symbolic link (O_NOFOLLOW) and must be a regular file
// with one name: anyone who can write a shared --out could otherwise plant a link there and have
// the pid written over the file it points to. Such a lock file is refused (OutputError naming it),
// not replaced: cranebench never makes one, so it is someone else's, and removing it is theirs to
// decide.
//
// A folder is one command's output: once locked, a folder that holds another kind of output
// (OutputKind, FolderContents) is refused, naming what it holds; nothing is replaced or mixed.
#pragma once

#include <atomic>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace cranebench {

// What a folder holds: `run`'s traces.h5, metrics.json and metrics.csv; a sweep's sweep.json,
// points/, traces/, aggregate.json and metrics files (a `merge` writes the same); `tune`'s
// tune-log.jsonl, best-gains.json and tune.json. kMerge is the merge command: its folder is a
// sweep's.
enum class OutputKind { kRun, kSweep, kMerge, kTune };

// "run", "sweep", "merge", "tune".
std::string_view OutputKindName(OutputKind kind);

// The outputs of another kind than `kind` that `folder` holds (names of its entries, in a fixed
// order; empty when it holds none, or does not exist). metrics.json and metrics.csv count as a
// run's only when nothing says the folder is a sweep's.
struct ForeignOutputs {
  OutputKind kind = OutputKind::kRun;  // whose they are (the first kind found)
  std::vector<std::string> names;
};
ForeignOutputs FolderContents(const std::filesystem::path& folder, OutputKind kind);

class FolderLock {
 public:
  enum class Mode { kFailIfHeld, kWait };
  // Creates the folder if needed, locks it, then refuses it if it holds another kind of output.
  // Throws OutputError:
  //   "output folder 'out' is in use by another cranebench (pid 1234): wait for it to finish, or
  //    use another --out" (kFailIfHeld; with kWait when the holder writes another kind);
  //   "output folder 'out' holds a sweep's outputs (sweep.json, points/): a run does not write into
  //    another command's folder: use another --out, or remove them";
  //   "cannot lock output folder 'out': 'out/.cranebench.lock' is a symbolic link, ...";
  // or the OS reason. With kWait and `cancel` raised while waiting: "interrupted while waiting".
  FolderLock(const std::filesystem::path& folder, OutputKind kind, Mode mode,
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
  // meanwhile). Throws OutputError when the lock file cannot be created, or is a symbolic link or
  // not a regular file (as FolderLock).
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
