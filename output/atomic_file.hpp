// Atomic file output (docs/design.md#outputs): a reader of an output path sees either the previous
// complete file or the new complete file, never a partial one.
//
// The protocol is the usual POSIX one:
//   1. create "<final>.cranebench.tmp.<pid>.<n>" in the SAME directory (O_CREAT | O_EXCL, mode
//      0666 & ~umask), so that rename(2) stays within one file system and is atomic;
//   2. write the bytes, fsync(2) the file;
//   3. rename(2) the temporary over the final name, then fsync(2) the directory so the new entry
//      survives a power loss.
// Any failure removes the temporary and throws OutputError naming the final path and the OS reason;
// an earlier file under the final name is left untouched. A crash between steps 1 and 3 can leave a
// "*.cranebench.tmp.*" file behind, but never a partial file under the final name.
//
// Thread safety: distinct objects may be used from distinct threads (the temporary names carry a
// process-wide atomic counter); one object must not be shared between threads.
#pragma once

#include <filesystem>
#include <string_view>

namespace cranebench {

// "<final>.cranebench.<tag>.<pid>.<n>" beside `final_path` (tag "tmp" for a new output, "old" for
// an earlier one moved aside): the pid separates concurrent processes, n (process-wide) separates
// objects of one process aimed at the same final path. "cranebench" makes it a name no user
// chooses: RemoveStaleTemporaries (output_commit.hpp) removes only names of exactly this form.
std::filesystem::path TemporarySibling(const std::filesystem::path& final_path,
                                       std::string_view tag);

// fsync(2) of a directory (empty: the current one), so that renames in it survive a power loss.
// Returns 0 or the errno; file systems that cannot fsync a directory (EINVAL) count as success.
int FsyncDirectory(const std::filesystem::path& directory);

// create_directories, or OutputError "cannot create output directory '<dir>': <reason>"; a
// dangling symbolic link on the way is named as such ("'out' is a dangling symbolic link (to
// 'gone')") rather than by the OS's "File exists".
void CreateOutputDirectory(const std::filesystem::path& directory);

// write(2) of all of `bytes` to `fd`, short writes and EINTR retried. Returns 0, or the errno of
// the failed write (what was written before it stays written).
int WriteAll(int fd, std::string_view bytes);

// Writes `content` to `path` atomically (steps 1-3 above). Throws OutputError:
//   "cannot create output file '<path>': <reason>"  (directory missing, not writable, ...)
//   "cannot write output file '<path>': <reason>"   (write, fsync or rename failed)
void WriteFileAtomically(const std::filesystem::path& path, std::string_view content);

// The building block of WriteFileAtomically and H5File: owns a temporary sibling of a final path
// from construction until Commit(). Destroying it without Commit() removes the temporary.
// Move-only; a moved-from object owns nothing.
class TemporaryOutputFile {
 public:
  // Creates the temporary file and keeps it open for reading and writing. Throws OutputError
  // "cannot create output file '<final_path>': <reason>" before anything is written.
  explicit TemporaryOutputFile(std::filesystem::path final_path);
  ~TemporaryOutputFile();

  TemporaryOutputFile(TemporaryOutputFile&& other) noexcept;
  TemporaryOutputFile& operator=(TemporaryOutputFile&& other) noexcept;
  TemporaryOutputFile(const TemporaryOutputFile&) = delete;
  TemporaryOutputFile& operator=(const TemporaryOutputFile&) = delete;

  const std::filesystem::path& final_path() const { return final_path_; }
  const std::filesystem::path& temp_path() const { return temp_path_; }
  bool committed() const { return committed_; }
  // The descriptor open for reading and writing on the temporary until Finish(), else -1. H5File
  // hands a duplicate to HDF5, which reads back what it wrote; Finish()'s fsync covers what was
  // written through it.
  int descriptor() const { return fd_; }

  // Appends bytes through the owned descriptor (short writes and EINTR are retried).
  // Throws OutputError "cannot write output file '<final_path>': <reason>".
  void Write(std::string_view bytes);

  // fsync + close the temporary, rename it to the final name, fsync the directory. Other writers
  // of the temporary must have finished; fsync flushes the whole file, so their data is covered.
  // Throws OutputError as Write() does; the object stays uncommitted and its destructor removes the
  // temporary. The one exception is a failed fsync of the directory: the rename has happened
  // (committed() is true) but durability is not guaranteed, so it still throws. Throws
  // std::logic_error if already committed or moved-from.
  void Commit();

  // The first half of Commit() for OutputCommit (output_commit.hpp), which puts several files in
  // place together: fsync + close the temporary, keep it under its temporary name. Throws as
  // Commit() does. Idempotent.
  void Finish();
  bool finished() const { return finished_; }
  // Called by OutputCommit once the temporary is in place under the final name: the object no
  // longer owns a temporary (nothing is removed on destruction).
  void MarkCommitted();

 private:
  [[noreturn]] void ThrowWriteError(std::string_view step, int error_number) const;
  void Discard() noexcept;

  std::filesystem::path final_path_;
  std::filesystem::path temp_path_;
  int fd_ = -1;
  bool committed_ = false;
  bool finished_ = false;
};

}  // namespace cranebench
