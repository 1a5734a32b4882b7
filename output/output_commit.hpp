// One commit per invocation: the outputs of a `run`, a sweep's final files or a `merge` replace
// the earlier ones all together or not at all, whatever fails (a rename refused by an immutable
// file, a full disk, a directory in the way).
//
// Every output is first written completely under its temporary name beside its final one
// (TemporaryOutputFile, H5File, then Finish(); a whole folder in a StagingFolder). Run() then
//   1. checks every final name: an existing one must be a regular file (a folder, for a staged
//      folder), else nothing changes;
//   2. moves aside the earlier outputs this invocation does not write (Remove: e.g. a traces.h5
//      when no traces are written), to "<final>.cranebench.old.<pid>.<n>";
//   3. puts each new file and folder in place: renameat2(RENAME_EXCHANGE) of temporary and final
//      name when the final exists (the earlier one then sits under the temporary name), a plain
//      rename when it does not (on a file system without RENAME_EXCHANGE: two renames);
//   4. fsyncs the folders, then deletes the earlier files and folders.
// A failure in 2 or 3 undoes every step already taken, in reverse order (each is a rename, and
// renames back), and throws OutputError naming the file and the reason: the folder then holds the
// earlier outputs, byte for byte. Between two exchanges a reader can see some files new and some
// old for microseconds; a crash (SIGKILL, power loss) inside that window can leave such a mix, and
// the temporaries, which the next invocation removes (RemoveStaleTemporaries). A folder is marked
// as a temporary (a file kStagingMarker inside) while it sits under a temporary name: the staged
// ones until they are put in place, the earlier ones from being moved aside until they are deleted.
#pragma once

#include <filesystem>
#include <vector>

#include "output/atomic_file.hpp"

namespace cranebench {

// The file that marks a folder under a temporary name as this tool's (RemoveStaleTemporaries
// removes a folder only with it).
inline constexpr const char* kStagingMarker = ".cranebench-staging";

// A folder being filled under the temporary name "<final>.cranebench.tmp.<pid>.<n>" beside its
// final one, to replace the final folder whole in an OutputCommit. Destroying it uncommitted
// removes it and everything in it.
class StagingFolder {
 public:
  // Creates the temporary folder (and the final one's parent) with its marker. Throws OutputError
  // "cannot create output directory '<final>': <reason>".
  explicit StagingFolder(std::filesystem::path final_path);
  ~StagingFolder();
  StagingFolder(const StagingFolder&) = delete;
  StagingFolder& operator=(const StagingFolder&) = delete;

  const std::filesystem::path& final_path() const { return final_path_; }
  const std::filesystem::path& temp_path() const { return temp_path_; }
  // Called by OutputCommit once the folder is in place under its final name.
  void MarkCommitted() { committed_ = true; }

  // Puts the file `from` at `relative` inside the folder: a hard link, or a copy when the two are
  // on different file systems or the file system has no hard links. A symbolic link is followed:
  // what goes in is its target's content, so the output is self-contained (it does not dangle
  // when it is moved or the input is deleted). `from` must be a regular file. Throws OutputError
  // naming the output the user named, final_path() / relative, never the temporary name.
  void AddFile(const std::filesystem::path& from, const std::filesystem::path& relative);
  // AddFile for every regular file below the folder `from` (links to files followed), into
  // `relative`, creating the folders on the way.
  void AddTree(const std::filesystem::path& from, const std::filesystem::path& relative);

 private:
  std::filesystem::path final_path_, temp_path_;
  bool committed_ = false;
};

class OutputCommit {
 public:
  // A finished temporary (TemporaryOutputFile::Finish) to put in place. Must outlive Run().
  void Replace(TemporaryOutputFile& file);
  // A filled staging folder to put in place of its final folder. Must outlive Run().
  void Replace(StagingFolder& folder);
  // An earlier output (file or folder) to remove in the same commit, if it exists.
  void Remove(std::filesystem::path earlier_output);
  // All or nothing (see above). Throws OutputError after restoring the earlier outputs.
  void Run();

 private:
  std::vector<TemporaryOutputFile*> files_;
  std::vector<StagingFolder*> folders_;
  std::vector<std::filesystem::path> removals_;
};

// Throws the OutputError Run() would throw when `final_path` exists and is not a regular file: a
// writer calls it for each of its outputs before any run.
void RequireReplaceable(const std::filesystem::path& final_path);

// Removes the temporaries that processes which no longer run left in `folder` (not below it), and
// nothing else: an entry named exactly "<name>.cranebench.tmp.<pid>.<n>" or
// "<name>.cranebench.old.<pid>.<n>" (TemporarySibling), owned by this user, whose pid is not a
// live process, and that is a regular file, or a folder holding kStagingMarker (then with
// everything in it). A user's file or folder that merely looks like one is never touched. Returns
// how many it removed.
int RemoveStaleTemporaries(const std::filesystem::path& folder);

}  // namespace cranebench
