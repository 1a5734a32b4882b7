// One commit per invocation: the outputs of a `run`, a sweep's final files or a `merge` replace
// the earlier ones all together or not at all, whatever fails (a rename refused by an immutable
// file, a full disk, a directory in the way).
//
// Every output is first written completely under its temporary name beside its final one
// (TemporaryOutputFile, H5File, then Finish()). Run() then
//   1. checks every final name: an existing one must be a regular file (else nothing changes);
//   2. moves aside the earlier outputs this invocation does not write (Remove: e.g. a traces.h5
//      when no traces are written), to "<final>.old.<pid>.<n>";
//   3. puts each new file in place: renameat2(RENAME_EXCHANGE) of temporary and final name when
//      the final exists (the earlier file then sits under the temporary name), a plain rename when
//      it does not (on a file system without RENAME_EXCHANGE: two renames);
//   4. fsyncs the folders, then deletes the earlier files.
// A failure in 2 or 3 undoes every step already taken, in reverse order (each is a rename, and
// renames back), and throws OutputError naming the file and the reason: the folder then holds the
// earlier outputs, byte for byte. Between two exchanges a reader can see some files new and some
// old for microseconds; a crash (SIGKILL, power loss) inside that window can leave such a mix, and
// the temporaries, which the next invocation removes (RemoveStaleTemporaries).
#pragma once

#include <filesystem>
#include <vector>

#include "results/output/atomic_file.hpp"

namespace cranebench {

class OutputCommit {
 public:
  // A finished temporary (TemporaryOutputFile::Finish) to put in place. Must outlive Run().
  void Replace(TemporaryOutputFile& file);
  // An earlier output to remove in the same commit, if it exists.
  void Remove(std::filesystem::path earlier_output);
  // All or nothing (see above). Throws OutputError after restoring the earlier outputs.
  void Run();

 private:
  std::vector<TemporaryOutputFile*> files_;
  std::vector<std::filesystem::path> removals_;
};

// Throws the OutputError Run() would throw when `final_path` exists and is not a regular file: a
// writer calls it for each of its outputs before any run.
void RequireReplaceable(const std::filesystem::path& final_path);

// Removes the temporaries ("<name>.tmp.<pid>.<n>", "<name>.old.<pid>.<n>") that processes which
// no longer run left in `folder` (not below it). Returns how many it removed.
int RemoveStaleTemporaries(const std::filesystem::path& folder);

}  // namespace cranebench
