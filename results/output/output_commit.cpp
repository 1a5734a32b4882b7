#include "results/output/output_commit.hpp"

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
};

bool Exists(const fs::path& path, struct stat* st) {
  return ::lstat(path.c_str(), st) == 0;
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
}

StagingFolder::~StagingFolder() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(temp_path_, ec);
}

void LinkOrCopyFile(const fs::path& from, const fs::path& to) {
  if (::link(from.c_str(), to.c_str()) == 0) return;
  const int link_error = errno;
  if (link_error != EXDEV && link_error != EPERM && link_error != EMLINK && link_error != ENOTSUP) {
    Fail(to, "link from '" + from.string() + "': " + ErrnoMessage(link_error));
  }
  std::FILE* in = std::fopen(from.c_str(), "rb");
  if (in == nullptr) Fail(to, "cannot read '" + from.string() + "': " + ErrnoMessage(errno));
  try {
    TemporaryOutputFile out(to);
    char buffer[1 << 16];
    std::size_t n;
    while ((n = std::fread(buffer, 1, sizeof buffer, in)) > 0) out.Write({buffer, n});
    if (std::ferror(in)) Fail(to, "cannot read '" + from.string() + "'");
    out.Commit();
  } catch (...) {
    std::fclose(in);
    throw;
  }
  std::fclose(in);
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
      done.push_back({Step::kMovedAside, r, aside, {}});
    }
    // 3. The new files and folders.
    const auto put_in_place = [&](const fs::path& temp, const fs::path& final_path) {
      struct stat st {};
      if (!Exists(final_path, &st)) {
        if (::rename(temp.c_str(), final_path.c_str()) != 0) {
          Fail(final_path, "rename: " + ErrnoMessage(errno));
        }
        done.push_back({Step::kRenamed, temp, final_path, {}});
        return;
      }
      if (::renameat2(AT_FDCWD, temp.c_str(), AT_FDCWD, final_path.c_str(), RENAME_EXCHANGE) == 0) {
        done.push_back({Step::kExchanged, temp, final_path, {}});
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
      done.push_back({Step::kTwoRenames, temp, final_path, aside});
    };
    for (StagingFolder* f : folders_) put_in_place(f->temp_path(), f->final_path());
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

int RemoveStaleTemporaries(const fs::path& folder) {
  int removed = 0;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    const std::string name = entry.path().filename().string();
    // "<name>.tmp.<pid>.<n>" or "<name>.old.<pid>.<n>"
    std::size_t marker = name.rfind(".tmp.");
    if (marker == std::string::npos) marker = name.rfind(".old.");
    if (marker == std::string::npos) continue;
    const std::string_view rest = std::string_view(name).substr(marker + 5);
    long pid = 0;
    const auto [end, error] = std::from_chars(rest.data(), rest.data() + rest.size(), pid);
    if (error != std::errc() || end == rest.data() || end == rest.data() + rest.size() ||
        *end != '.') {
      continue;
    }
    if (pid <= 0 || pid == static_cast<long>(::getpid())) continue;
    if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;  // still running
    std::error_code remove_error;
    if (entry.is_symlink(remove_error)) continue;
    if (fs::remove_all(entry.path(), remove_error) > 0 && !remove_error) ++removed;
  }
  return removed;
}

}  // namespace cranebench
