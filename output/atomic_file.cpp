#include "output/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>

#include "core/error.hpp"

namespace cranebench {
std::filesystem::path TemporarySibling(const std::filesystem::path& final_path,
                                       std::string_view tag) {
  static std::atomic<unsigned long> counter{0};
  std::string name = final_path.string();
  name += ".cranebench.";
  name += tag;
  name += '.';
  name += std::to_string(static_cast<long>(::getpid()));
  name += '.';
  name += std::to_string(counter.fetch_add(1, std::memory_order_relaxed));
  return std::filesystem::path(std::move(name));
}

int FsyncDirectory(const std::filesystem::path& directory) {
  const std::filesystem::path target = directory.empty() ? "." : directory;
  const int fd = ::open(target.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return errno;
  int result = 0;
  if (::fsync(fd) != 0 && errno != EINVAL) result = errno;
  ::close(fd);
  return result;
}

void CreateOutputDirectory(const std::filesystem::path& directory) {
  std::error_code ec;
  std::filesystem::create_directories(directory, ec);
  if (!ec) return;
  // create_directories says "File exists" for a link to nothing: name the link and its target.
  for (std::filesystem::path p = directory; !p.empty(); p = p.parent_path()) {
    std::error_code link_error;
    if (std::filesystem::is_symlink(std::filesystem::symlink_status(p, link_error)) &&
        !std::filesystem::exists(p, link_error)) {
      throw OutputError("cannot create output directory '" + directory.string() + "': '" +
                        p.string() + "' is a dangling symbolic link (to '" +
                        std::filesystem::read_symlink(p, link_error).string() +
                        "'): create its target, or remove the link");
    }
    if (p == p.parent_path()) break;
  }
  throw OutputError("cannot create output directory '" + directory.string() + "': " + ec.message());
}

TemporaryOutputFile::TemporaryOutputFile(std::filesystem::path final_path)
    : final_path_(std::move(final_path)), temp_path_(TemporarySibling(final_path_, "tmp")) {
  // Read and write: HDF5 reads back through H5File's duplicate of this descriptor what it wrote
  // once the file's metadata outgrows its caches (about 40 runs); pread on O_WRONLY gives EBADF.
  do {
    fd_ = ::open(temp_path_.c_str(), O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  } while (fd_ < 0 && errno == EINTR);
  if (fd_ < 0) {
    const int error_number = errno;
    temp_path_.clear();  // nothing was created, nothing to remove
    throw OutputError("cannot create output file '" + final_path_.string() +
                      "': " + ErrnoMessage(error_number));
  }
}

TemporaryOutputFile::~TemporaryOutputFile() {
  Discard();
}

TemporaryOutputFile::TemporaryOutputFile(TemporaryOutputFile&& other) noexcept
    : final_path_(std::move(other.final_path_)),
      temp_path_(std::exchange(other.temp_path_, {})),
      fd_(std::exchange(other.fd_, -1)),
      committed_(std::exchange(other.committed_, false)),
      finished_(std::exchange(other.finished_, false)) {}

TemporaryOutputFile& TemporaryOutputFile::operator=(TemporaryOutputFile&& other) noexcept {
  if (this != &other) {
    Discard();
    final_path_ = std::move(other.final_path_);
    temp_path_ = std::exchange(other.temp_path_, {});
    fd_ = std::exchange(other.fd_, -1);
    committed_ = std::exchange(other.committed_, false);
    finished_ = std::exchange(other.finished_, false);
  }
  return *this;
}

void TemporaryOutputFile::Discard() noexcept {
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
  if (!committed_ && !temp_path_.empty()) {
    ::unlink(temp_path_.c_str());
  }
  temp_path_.clear();
}

void TemporaryOutputFile::ThrowWriteError(std::string_view step, int error_number) const {
  std::string message = "cannot write output file '" + final_path_.string() + "': ";
  message += step;
  message += ": ";
  message += ErrnoMessage(error_number);
  throw OutputError(message);
}

int WriteAll(int fd, std::string_view bytes) {
  const char* cursor = bytes.data();
  std::size_t remaining = bytes.size();
  while (remaining > 0) {
    const ssize_t written = ::write(fd, cursor, remaining);
    if (written < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    cursor += written;
    remaining -= static_cast<std::size_t>(written);
  }
  return 0;
}

void TemporaryOutputFile::Write(std::string_view bytes) {
  if (fd_ < 0) throw std::logic_error("TemporaryOutputFile::Write after Commit or move");
  if (const int error_number = WriteAll(fd_, bytes); error_number != 0) {
    ThrowWriteError("write", error_number);
  }
}

void TemporaryOutputFile::Finish() {
  if (committed_ || temp_path_.empty()) {
    throw std::logic_error("TemporaryOutputFile::Finish on a committed or moved-from object");
  }
  if (finished_) return;
  if (::fsync(fd_) != 0) ThrowWriteError("fsync", errno);
  // close() can report a deferred write error (NFS); the descriptor is gone either way.
  const int close_result = ::close(std::exchange(fd_, -1));
  if (close_result != 0 && errno != EINTR) ThrowWriteError("close", errno);
  finished_ = true;
}

void TemporaryOutputFile::MarkCommitted() {
  committed_ = true;
  temp_path_.clear();
}

void TemporaryOutputFile::Commit() {
  if (committed_ || temp_path_.empty()) {
    throw std::logic_error("TemporaryOutputFile::Commit on a committed or moved-from object");
  }
  Finish();
  if (::rename(temp_path_.c_str(), final_path_.c_str()) != 0) ThrowWriteError("rename", errno);
  committed_ = true;
  temp_path_.clear();
  if (const int error_number = FsyncDirectory(final_path_.parent_path()); error_number != 0) {
    ThrowWriteError("fsync of the directory", error_number);
  }
}

void WriteFileAtomically(const std::filesystem::path& path, std::string_view content) {
  TemporaryOutputFile file(path);
  file.Write(content);
  file.Commit();
}

}  // namespace cranebench
