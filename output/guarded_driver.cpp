#include "output/detail/guarded_driver.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <limits>
#include <new>
#include <type_traits>

namespace cranebench::h5_detail {

void IoGuard::Fail(const char* call, int error) {
  if (error_number == 0) {
    error_number = error;
    failed_call = call;
  }
  diverted = true;
}

void IoGuard::Overlay(haddr_t address, unsigned char* buffer, std::size_t size) const {
  for (const Patch& patch : patches) {
    const haddr_t begin = std::max(address, patch.address);
    const haddr_t end = std::min(address + size, patch.address + patch.bytes.size());
    if (begin < end) {
      std::memcpy(buffer + (begin - address), patch.bytes.data() + (begin - patch.address),
                  static_cast<std::size_t>(end - begin));
    }
  }
}

namespace {

// sec2 semantics: reads past the end give zeros, truncate sets the size to the end of allocation.

struct DriverFile {
  H5FD_t pub;  // filled by HDF5; must come first
  int fd;
  haddr_t eoa;
  haddr_t eof;
  dev_t device;
  ino_t inode;
  IoGuard* guard;
};
static_assert(std::is_standard_layout_v<DriverFile>, "HDF5 casts H5FD_t* to DriverFile*");

DriverFile* AsDriverFile(H5FD_t* file) {
  return reinterpret_cast<DriverFile*>(file);
}
const DriverFile* AsDriverFile(const H5FD_t* file) {
  return reinterpret_cast<const DriverFile*>(file);
}

constexpr haddr_t kMaxAddress = static_cast<haddr_t>(std::numeric_limits<off_t>::max());

H5FD_t* DriverOpen(const char* /*name*/, unsigned flags, hid_t fapl, haddr_t maxaddr) {
  const auto* config = static_cast<const DriverConfig*>(H5Pget_driver_info(fapl));
  if (config == nullptr || config->guard == nullptr || maxaddr == 0 || maxaddr > kMaxAddress) {
    return nullptr;
  }
  const int fd = ::fcntl(config->fd, F_DUPFD_CLOEXEC, 0);
  if (fd < 0) {
    config->guard->Fail("open", errno);
    return nullptr;
  }
  // HDF5 reads back what it wrote once the file's metadata outgrows its caches: a descriptor
  // without read access would fail only then, many runs later. Refused here, before any run.
  const int status_flags = ::fcntl(fd, F_GETFL);
  if (status_flags < 0 || (status_flags & O_ACCMODE) != O_RDWR) {
    config->guard->Fail("open", status_flags < 0 ? errno : EBADF);
    ::close(fd);
    return nullptr;
  }
  struct stat info {};
  if (((flags & H5F_ACC_TRUNC) != 0 && ::ftruncate(fd, 0) != 0) || ::fstat(fd, &info) != 0) {
    config->guard->Fail("open", errno);
    ::close(fd);
    return nullptr;
  }
  auto* file = new (std::nothrow) DriverFile{};
  if (file == nullptr) {
    ::close(fd);
    return nullptr;
  }
  file->fd = fd;
  file->eof = static_cast<haddr_t>(info.st_size);
  file->device = info.st_dev;
  file->inode = info.st_ino;
  file->guard = config->guard;
  return &file->pub;
}

herr_t DriverClose(H5FD_t* base) {
  DriverFile* file = AsDriverFile(base);
  // close() reports deferred write errors (NFS); after a diversion nothing was meant to land.
  if (::close(file->fd) != 0 && !file->guard->diverted) file->guard->Fail("close", errno);
  delete file;
  return 0;
}

int DriverCompare(const H5FD_t* a, const H5FD_t* b) {
  const DriverFile* f1 = AsDriverFile(a);
  const DriverFile* f2 = AsDriverFile(b);
  if (f1->device != f2->device) return f1->device < f2->device ? -1 : 1;
  if (f1->inode != f2->inode) return f1->inode < f2->inode ? -1 : 1;
  return 0;
}

herr_t DriverQuery(const H5FD_t* /*file*/, unsigned long* flags) {
  // Exactly sec2's features, so that the file layout (and every byte) is the one sec2 would give.
  if (flags != nullptr) {
    *flags = H5FD_FEAT_AGGREGATE_METADATA | H5FD_FEAT_ACCUMULATE_METADATA | H5FD_FEAT_DATA_SIEVE |
             H5FD_FEAT_AGGREGATE_SMALLDATA | H5FD_FEAT_POSIX_COMPAT_HANDLE |
             H5FD_FEAT_SUPPORTS_SWMR_IO | H5FD_FEAT_DEFAULT_VFD_COMPATIBLE;
  }
  return 0;
}

haddr_t DriverGetEoa(const H5FD_t* file, H5FD_mem_t /*type*/) {
  return AsDriverFile(file)->eoa;
}

herr_t DriverSetEoa(H5FD_t* file, H5FD_mem_t /*type*/, haddr_t address) {
  AsDriverFile(file)->eoa = address;
  return 0;
}

haddr_t DriverGetEof(const H5FD_t* file, H5FD_mem_t /*type*/) {
  return AsDriverFile(file)->eof;
}

herr_t DriverGetHandle(H5FD_t* file, hid_t /*fapl*/, void** handle) {
  if (handle == nullptr) return -1;
  *handle = &AsDriverFile(file)->fd;
  return 0;
}

herr_t DriverRead(H5FD_t* base, H5FD_mem_t /*type*/, hid_t /*dxpl*/, haddr_t address,
                  std::size_t size, void* buffer) {
  DriverFile* file = AsDriverFile(base);
  if (address > kMaxAddress || size > kMaxAddress - address) return -1;
  auto* out = static_cast<unsigned char*>(buffer);
  std::size_t done = 0;
  while (done < size) {
    const ssize_t n =
        ::pread(file->fd, out + done, size - done, static_cast<off_t>(address + done));
    if (n < 0) {
      if (errno == EINTR) continue;
      file->guard->Fail("read", errno);
      return -1;  // no data to give; HDF5 sees a read error
    }
    if (n == 0) {  // past the end of the file, inside the address space
      std::memset(out + done, 0, size - done);
      break;
    }
    done += static_cast<std::size_t>(n);
  }
  file->guard->Overlay(address, out, size);
  return 0;
}

herr_t DriverWrite(H5FD_t* base, H5FD_mem_t /*type*/, hid_t /*dxpl*/, haddr_t address,
                   std::size_t size, const void* buffer) {
  DriverFile* file = AsDriverFile(base);
  IoGuard& guard = *file->guard;
  if (address > kMaxAddress || size > kMaxAddress - address) return -1;
  const auto* in = static_cast<const unsigned char*>(buffer);
  std::size_t done = 0;
  while (!guard.diverted && done < size) {
    const ssize_t n =
        ::pwrite(file->fd, in + done, size - done, static_cast<off_t>(address + done));
    if (n < 0) {
      if (errno == EINTR) continue;
      guard.Fail("write", errno);
      break;
    }
    done += static_cast<std::size_t>(n);
  }
  if (guard.diverted) {
    try {
      guard.patches.push_back({address, std::vector<unsigned char>(in, in + size)});
    } catch (const std::bad_alloc&) {
      return -1;
    }
  }
  file->eof = std::max(file->eof, address + size);
  return 0;
}

herr_t DriverTruncate(H5FD_t* base, hid_t /*dxpl*/, hbool_t /*closing*/) {
  DriverFile* file = AsDriverFile(base);
  if (file->eoa != file->eof) {
    if (!file->guard->diverted && ::ftruncate(file->fd, static_cast<off_t>(file->eoa)) != 0) {
      file->guard->Fail("truncate", errno);
    }
    file->eof = file->eoa;
  }
  return 0;
}

hid_t g_driver_id = H5I_INVALID_HID;

herr_t DriverTerminate() {
  g_driver_id = H5I_INVALID_HID;
  return 0;
}

// Every member spelled out, in declaration order; null callbacks get HDF5's defaults.
const H5FD_class_t kDriverClass = {
    .name = "cranebench_guarded_sec2",
    .maxaddr = kMaxAddress,
    .fc_degree = H5F_CLOSE_STRONG,
    .terminate = DriverTerminate,
    .sb_size = nullptr,
    .sb_encode = nullptr,
    .sb_decode = nullptr,
    .fapl_size = sizeof(DriverConfig),  // copied and freed by HDF5 with memcpy and free
    .fapl_get = nullptr,
    .fapl_copy = nullptr,
    .fapl_free = nullptr,
    .dxpl_size = 0,
    .dxpl_copy = nullptr,
    .dxpl_free = nullptr,
    .open = DriverOpen,
    .close = DriverClose,
    .cmp = DriverCompare,
    .query = DriverQuery,
    .get_type_map = nullptr,
    .alloc = nullptr,
    .free = nullptr,
    .get_eoa = DriverGetEoa,
    .set_eoa = DriverSetEoa,
    .get_eof = DriverGetEof,
    .get_handle = DriverGetHandle,
    .read = DriverRead,
    .write = DriverWrite,
    .flush = nullptr,
    .truncate = DriverTruncate,
    .lock = nullptr,  // the temporary is private to this process
    .unlock = nullptr,
    .fl_map = H5FD_FLMAP_DICHOTOMY,
};

}  // namespace

hid_t GuardedDriverId() {
  if (g_driver_id < 0 || H5Iis_valid(g_driver_id) <= 0) g_driver_id = H5FDregister(&kDriverClass);
  return g_driver_id;
}

}  // namespace cranebench::h5_detail
