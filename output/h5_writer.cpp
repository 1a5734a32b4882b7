#include "output/h5_writer.hpp"

#include <fcntl.h>
#include <libdeflate.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <mutex>
#include <new>
#include <numbers>
#include <stdexcept>
#include <system_error>
#include <type_traits>

#include "core/error.hpp"

namespace cranebench {
namespace h5_detail {

// Shared between H5File and the driver callbacks of its file. `diverted` is set by the first
// failure or by H5File::Discard; from then on writes land in `patches` instead of the disk, so
// HDF5 keeps reading what it wrote and every flush and close succeeds.
struct IoGuard {
  struct Patch {
    haddr_t address;
    std::vector<unsigned char> bytes;
  };

  int error_number = 0;          // of the first failed system call; 0 while all succeeded
  const char* failed_call = "";  // "write", "truncate", "read", "open" or "close"
  bool diverted = false;
  std::vector<Patch> patches;  // in write order: a later patch wins where they overlap

  void Fail(const char* call, int error) {
    if (error_number == 0) {
      error_number = error;
      failed_call = call;
    }
    diverted = true;
  }

  void Overlay(haddr_t address, unsigned char* buffer, std::size_t size) const {
    for (const Patch& patch : patches) {
      const haddr_t begin = std::max(address, patch.address);
      const haddr_t end = std::min(address + size, patch.address + patch.bytes.size());
      if (begin < end) {
        std::memcpy(buffer + (begin - address), patch.bytes.data() + (begin - patch.address),
                    static_cast<std::size_t>(end - begin));
      }
    }
  }
};

}  // namespace h5_detail

namespace {

using h5_detail::IoGuard;

// Every HDF5 call made here holds this lock (see THREAD SAFETY in h5_writer.hpp: needed with a
// libhdf5 built without thread safety, and it keeps a failed call and the error stack it left
// together). Recursive: public members call each other.
std::recursive_mutex& Hdf5Mutex() {
  static std::recursive_mutex mutex;
  return mutex;
}
// Held around every HDF5 call of this file. A thread's first one also switches off HDF5's automatic
// printing of error stacks, which the thread-safe build keeps per thread: so no thread (a worker,
// the completion thread) ever prints HDF5-DIAG; the errors are reported through TakeHdf5ErrorStack.
class Hdf5Lock {
 public:
  explicit Hdf5Lock(std::recursive_mutex& mutex) : lock_(mutex) {
    thread_local bool printing_off = false;
    if (!printing_off) {
      (void)H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
      printing_off = true;
    }
  }

 private:
  std::lock_guard<std::recursive_mutex> lock_;
};

// ---- The guarded driver: sec2 semantics (reads past the end give zeros, truncate sets the size to
// the end of allocation) on a duplicate of the TemporaryOutputFile descriptor. It never returns a
// write, truncate or close failure to HDF5: see the header.

struct DriverConfig {  // the fapl's driver info, copied by HDF5 with memcpy
  int fd;
  IoGuard* guard;
};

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

// Registered on first use, and again if the library was closed (H5close) in between.
hid_t GuardedDriverId() {
  if (g_driver_id < 0 || H5Iis_valid(g_driver_id) <= 0) g_driver_id = H5FDregister(&kDriverClass);
  return g_driver_id;
}

// ---- Errors

// One column per chunk, at most 512 KiB (65536 rows): HDF5's default chunk cache holds one (1 MiB).
constexpr std::size_t kMaxChunkBytes = 512 * 1024;
constexpr std::size_t kMaxChunkRows = kMaxChunkBytes / sizeof(double);
// The deflate level written into the filter pipeline and used for the deflated byte planes
// (measured: docs/performance.md "Output cost and parallel scaling").
constexpr int kDeflateLevel = 1;

struct ErrorEntry {
  std::string function;
  std::string description;
};

herr_t CollectErrorEntry(unsigned /*n*/, const H5E_error2_t* entry, void* client_data) {
  static_cast<std::vector<ErrorEntry>*>(client_data)
      ->push_back({entry->func_name != nullptr ? entry->func_name : "?",
                   entry->desc != nullptr ? entry->desc : ""});
  return 0;
}

std::string OneLine(std::string text) {
  std::replace(text.begin(), text.end(), '\n', ' ');
  return text;
}

// Where an HDF5 call is made, for messages: "cannot write output file '<file>': <action>
// '<object>': ...". The guard, if any, has priority: an I/O failure explains the HDF5 one.
struct Where {
  const std::filesystem::path& file;
  const IoGuard* guard;
  std::string_view action;
  std::string_view object;
};

std::string Prefix(const Where& where) {
  std::string message = "cannot write output file '" + where.file.string() + "': ";
  message += where.action;
  if (!where.object.empty()) {
    message += " '";
    message += where.object;
    message += "'";
  }
  return message + ": ";
}

[[noreturn]] void ThrowIoFailure(const Where& where) {
  (void)TakeHdf5ErrorStack();
  throw OutputError(Prefix(where) + where.guard->failed_call +
                    " failed: " + std::generic_category().message(where.guard->error_number));
}

[[noreturn]] void ThrowHdf5(const Where& where, std::string_view function) {
  if (where.guard != nullptr && where.guard->error_number != 0) ThrowIoFailure(where);
  std::string message = Prefix(where);
  message += function;
  message += " failed";
  const std::string stack = TakeHdf5ErrorStack();
  if (!stack.empty()) message += ": " + stack;
  throw OutputError(message);
}

// HDF5 reports failure as a negative hid_t, herr_t or htri_t.
template <typename Result>
Result Check(Result result, const Where& where, std::string_view function) {
  if (result < 0) ThrowHdf5(where, function);
  return result;
}

// ---- Names and paths

void RequireColumns(std::string_view name, std::size_t cols,
                    const std::vector<std::string>& columns) {
  if (columns.size() != cols) {
    throw std::invalid_argument("dataset '" + std::string(name) +
                                "': " + std::to_string(columns.size()) + " column names for " +
                                std::to_string(cols) + " columns");
  }
}

// EncodedDataset's caller mistakes, named after the dataset.
template <typename Encode>
EncodedDataset EncodeNamed(std::string_view name, const Encode& encode) {
  try {
    return encode();
  } catch (const std::invalid_argument& error) {
    throw std::invalid_argument("dataset '" + std::string(name) + "': " + error.what());
  }
}

void RequireName(std::string_view name, std::string_view what) {
  if (name.empty() || name == "." || name == ".." || name.find('/') != std::string_view::npos) {
    throw std::invalid_argument(std::string(what) + " name '" + std::string(name) +
                                "' must be non-empty, not '.' or '..', and contain no '/'");
  }
}

// "/runs/harsh/asmc" -> {"runs", "harsh", "asmc"}; "/" and "" -> {}. Repeated slashes collapse.
std::vector<std::string> SplitPath(std::string_view path) {
  std::vector<std::string> parts;
  std::size_t begin = 0;
  while (begin <= path.size()) {
    const std::size_t end = std::min(path.find('/', begin), path.size());
    const std::string_view part = path.substr(begin, end - begin);
    if (!part.empty()) {
      if (part == "." || part == "..") {
        throw std::invalid_argument("HDF5 path '" + std::string(path) +
                                    "' must not contain '.' or '..' components");
      }
      parts.emplace_back(part);
    }
    begin = end + 1;
  }
  return parts;
}

std::string JoinPath(const std::vector<std::string>& parts, std::size_t count) {
  if (count == 0) return "/";
  std::string out;
  for (std::size_t i = 0; i < count; ++i) out += "/" + parts[i];
  return out;
}

// ---- Attributes

H5DatatypeId MakeUtf8StringType(const Where& where) {
  H5DatatypeId type(Check(H5Tcopy(H5T_C_S1), where, "H5Tcopy"));
  Check(H5Tset_size(type.get(), H5T_VARIABLE), where, "H5Tset_size");
  Check(H5Tset_cset(type.get(), H5T_CSET_UTF8), where, "H5Tset_cset");
  return type;
}

// Replaces (deletes, then creates) attribute `name` of `object`.
void WriteAttribute(hid_t object, const Where& where, std::string_view name, hid_t file_type,
                    hid_t memory_type, hid_t space, const void* value) {
  const std::string attribute_name(name);
  const htri_t exists = Check(H5Aexists(object, attribute_name.c_str()), where, "H5Aexists");
  if (exists > 0) Check(H5Adelete(object, attribute_name.c_str()), where, "H5Adelete");
  H5AttributeId attribute(
      Check(H5Acreate2(object, attribute_name.c_str(), file_type, space, H5P_DEFAULT, H5P_DEFAULT),
            where, "H5Acreate2"));
  Check(H5Awrite(attribute.get(), memory_type, value), where, "H5Awrite");
  Check(attribute.Close(), where, "H5Aclose");
}

void WriteStringAttribute(hid_t object, const Where& where, std::string_view name,
                          std::string_view value) {
  const H5DatatypeId type = MakeUtf8StringType(where);
  H5DataspaceId space(Check(H5Screate(H5S_SCALAR), where, "H5Screate"));
  const std::string copy(value);  // NUL-terminated for the variable-length string
  const char* pointer = copy.c_str();
  WriteAttribute(object, where, name, type.get(), type.get(), space.get(), &pointer);
}

void WriteScalarAttribute(hid_t object, const Where& where, std::string_view name, hid_t file_type,
                          hid_t memory_type, const void* value) {
  H5DataspaceId space(Check(H5Screate(H5S_SCALAR), where, "H5Screate"));
  WriteAttribute(object, where, name, file_type, memory_type, space.get(), value);
}

void WriteStringArrayAttribute(hid_t object, const Where& where, std::string_view name,
                               const std::vector<std::string>& values) {
  const H5DatatypeId type = MakeUtf8StringType(where);
  const hsize_t dims[1] = {values.size()};
  H5DataspaceId space(Check(H5Screate_simple(1, dims, nullptr), where, "H5Screate_simple"));
  std::vector<const char*> pointers;
  pointers.reserve(values.size() + 1);
  for (const std::string& value : values) pointers.push_back(value.c_str());
  pointers.push_back(nullptr);  // an empty array still needs a valid buffer address
  WriteAttribute(object, where, name, type.get(), type.get(), space.get(), pointers.data());
}

// ---- File creation

// Rejects a build whose filters could only decode: the file would silently be uncompressed.
void RequireFilter(const std::filesystem::path& file, H5Z_filter_t filter, std::string_view name) {
  unsigned info = 0;
  if (H5Zfilter_avail(filter) <= 0 || H5Zget_filter_info(filter, &info) < 0 ||
      (info & H5Z_FILTER_CONFIG_ENCODE_ENABLED) == 0) {
    (void)TakeHdf5ErrorStack();
    throw OutputError("cannot create output file '" + file.string() +
                      "': this HDF5 library cannot encode with the " + std::string(name) +
                      " filter");
  }
}

// Runs before the temporary exists, so that a missing filter leaves nothing behind.
std::filesystem::path PrepareHdf5(std::filesystem::path final_path) {
  const Hdf5Lock lock(Hdf5Mutex());
  RequireFilter(final_path, H5Z_FILTER_SHUFFLE, "shuffle");
  RequireFilter(final_path, H5Z_FILTER_DEFLATE, "deflate");
  return final_path;
}

// ---- Encoding chunks (no HDF5 calls: any thread)

// H5Dwrite_chunk stores bytes as they are, without HDF5's conversion from the memory type: the
// chunks hold native doubles, which must be the file's IEEE little-endian ones.
static_assert(std::endian::native == std::endian::little,
              "EncodedDataset stores native doubles as H5T_IEEE_F64LE");

struct CompressorDeleter {
  void operator()(libdeflate_compressor* c) const { libdeflate_free_compressor(c); }
};
using Compressor = std::unique_ptr<libdeflate_compressor, CompressorDeleter>;

// One compressor per thread, made on first use (about 0.5 MB of state, reused for every chunk).
libdeflate_compressor* ThreadCompressor() {
  thread_local const Compressor compressor(libdeflate_alloc_compressor(kDeflateLevel));
  if (!compressor) throw std::bad_alloc();
  return compressor.get();
}

// HDF5's shuffle filter for 8-byte elements, fused with taking column `col` of row-major data:
// byte b of element e goes to b·n + e, so that the slowly varying sign/exponent bytes of
// neighbouring values sit side by side for deflate. Elements [count, n) are the zero padding of
// an edge chunk.
void ShuffleColumn(const double* data, std::size_t cols, std::size_t col, std::size_t count,
                   std::size_t n, unsigned char* out) {
  for (std::size_t e = 0; e < count; ++e) {
    const auto bits = std::bit_cast<std::uint64_t>(data[e * cols + col]);
    for (std::size_t b = 0; b < sizeof(double); ++b) {
      out[b * n + e] = static_cast<unsigned char>(bits >> (8 * b));
    }
  }
  for (std::size_t b = 0; b < sizeof(double); ++b) {
    std::fill(out + b * n + count, out + (b + 1) * n, static_cast<unsigned char>(0));
  }
}

// Whether deflate would gain less than ~6 % on a byte plane: its order-0 entropy, estimated from
// every 4th byte with the Miller–Madow bias correction ((K − 1)/(2m ln 2) for K distinct values
// in m samples), above 7.5 bits per byte. The low mantissa bytes of simulated doubles are such
// planes: deflate spends most of its time on them for next to nothing (on the shipped matrix 7.5
// instead of 7.9 costs 0.2 % of size and saves ~9 % of the encoding: docs/performance.md).
bool LooksIncompressible(const unsigned char* plane, std::size_t n) {
  constexpr std::size_t kStride = 4;
  std::uint32_t count[256] = {};
  std::size_t m = 0;
  for (std::size_t i = 0; i < n; i += kStride, ++m) ++count[plane[i]];
  double bits = 0.0;
  int distinct = 0;
  for (const std::uint32_t c : count) {
    if (c == 0) continue;
    ++distinct;
    const double p = static_cast<double>(c) / static_cast<double>(m);
    bits -= p * std::log2(p);
  }
  bits += (distinct - 1) / (2.0 * static_cast<double>(m) * std::numbers::ln2);
  return bits > 7.5;
}

// The layout's chunk rows (see the header): the fewest chunks of ≤ 65536 rows (one column,
// ≤ 512 KiB), rows spread evenly over them so the zero-padded tail of the last is under one row
// per chunk.
std::size_t RowsPerChunk(std::size_t rows) {
  if (rows == 0) return 1;
  const std::size_t chunks = (rows + kMaxChunkRows - 1) / kMaxChunkRows;
  return (rows + chunks - 1) / chunks;
}

}  // namespace

// One zlib stream (RFC 1950) of `bytes` shuffled bytes of n-element planes: the leading planes
// that look incompressible as stored deflate blocks (RFC 1951 §3.2.4, BTYPE 00), the rest
// deflated by libdeflate as the final block(s), then the Adler-32 of the whole chunk. Any
// inflater, HDF5's deflate filter among them, decodes it; only the encoder's effort is spared.
std::vector<unsigned char> EncodeShuffledChunk(libdeflate_compressor* compressor,
                                               const unsigned char* in, std::size_t n) {
  constexpr std::size_t kMaxStoredBlock = 65535;
  const std::size_t bytes = n * sizeof(double);
  std::size_t planes = 0;
  while (planes < sizeof(double) && LooksIncompressible(in + planes * n, n)) ++planes;
  const std::size_t stored = planes * n, rest = bytes - stored;
  const std::size_t blocks = (stored + kMaxStoredBlock - 1) / kMaxStoredBlock;
  // Assembled in a per-thread buffer that only grows, then copied out at its exact size: a
  // zero-filled vector of the bound per chunk cost a memset and fresh pages for nothing.
  thread_local std::vector<unsigned char> scratch;
  const std::size_t bound =
      2 + stored + 5 * blocks + libdeflate_deflate_compress_bound(compressor, rest) + 4;
  if (scratch.size() < bound) scratch.resize(bound);
  unsigned char* out = scratch.data();
  std::size_t k = 0;
  out[k++] = 0x78;  // CMF: deflate, 32 KiB window
  out[k++] = 0x01;  // FLG: fastest, no dictionary; (0x78·256 + 0x01) mod 31 = 0
  for (std::size_t first = 0; first < stored; first += kMaxStoredBlock) {
    const std::size_t len = std::min(kMaxStoredBlock, stored - first);
    // BFINAL (set on the last block when nothing is deflated), BTYPE 00, padded to the byte.
    out[k++] = rest == 0 && first + len == stored ? 1 : 0;
    out[k++] = static_cast<unsigned char>(len);
    out[k++] = static_cast<unsigned char>(len >> 8);
    out[k++] = static_cast<unsigned char>(~len);
    out[k++] = static_cast<unsigned char>(~len >> 8);
    std::memcpy(out + k, in + first, len);
    k += len;
  }
  if (rest > 0) {
    // 0 means the output did not fit, which the bound rules out; checked all the same.
    const std::size_t size =
        libdeflate_deflate_compress(compressor, in + stored, rest, out + k, bound - k);
    if (size == 0)
      throw std::runtime_error("libdeflate_deflate_compress: output exceeds its bound");
    k += size;
  }
  const std::uint32_t adler = libdeflate_adler32(1, in, bytes);
  for (int shift = 24; shift >= 0; shift -= 8)
    out[k++] = static_cast<unsigned char>(adler >> shift);
  return std::vector<unsigned char>(out, out + k);
}

EncodedDataset EncodedDataset::Matrix(const double* data, std::size_t rows, std::size_t cols) {
  return EncodedDataset(data, rows, cols, /*as_vector=*/false);
}

EncodedDataset EncodedDataset::Vector(const double* data, std::size_t length) {
  return EncodedDataset(data, length, 1, /*as_vector=*/true);
}

EncodedDataset::EncodedDataset(const double* data, std::size_t rows, std::size_t cols,
                               bool as_vector)
    : rows_(rows), cols_(cols), as_vector_(as_vector) {
  if (cols == 0) throw std::invalid_argument("cols must be >= 1");
  if (data == nullptr && rows > 0) {
    throw std::invalid_argument("null data for " + std::to_string(rows) + " rows");
  }
  if (rows > std::numeric_limits<std::size_t>::max() / sizeof(double) / cols) {
    throw std::invalid_argument("rows * cols overflows");
  }
  rows_per_chunk_ = RowsPerChunk(rows);
  if (rows == 0) return;
  const std::size_t n = rows_per_chunk_;
  thread_local std::vector<unsigned char> shuffled;  // grows only, like EncodeChunk's buffer
  if (shuffled.size() < n * sizeof(double)) shuffled.resize(n * sizeof(double));
  chunks_.reserve(((rows + n - 1) / n) * cols);
  for (std::size_t first = 0; first < rows; first += n) {
    for (std::size_t col = 0; col < cols; ++col) {
      ShuffleColumn(data + first * cols, cols, col, std::min(n, rows - first), n, shuffled.data());
      chunks_.push_back(EncodeShuffledChunk(ThreadCompressor(), shuffled.data(), n));
    }
  }
}

std::size_t EncodedDataset::stored_bytes() const {
  std::size_t total = 0;
  for (const std::vector<unsigned char>& c : chunks_) total += c.size();
  return total;
}

void DisableHdf5ErrorPrinting() {
  const Hdf5Lock lock(Hdf5Mutex());
  (void)H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

std::string TakeHdf5ErrorStack() {
  const Hdf5Lock lock(Hdf5Mutex());
  // Taking a copy clears the default stack.
  const hid_t stack = H5Eget_current_stack();
  if (stack < 0) return "(HDF5 error stack unavailable)";
  std::vector<ErrorEntry> entries;
  (void)H5Ewalk2(stack, H5E_WALK_DOWNWARD, CollectErrorEntry, &entries);
  (void)H5Eclose_stack(stack);
  if (entries.empty()) return "";
  std::string out = OneLine(entries.front().description);
  if (entries.size() > 1) {
    out += ": " + entries.back().function + "(): " + OneLine(entries.back().description);
  }
  return out;
}

H5File::H5File(std::filesystem::path final_path)
    : temp_(PrepareHdf5(std::move(final_path))), guard_(std::make_unique<IoGuard>()) {
  const Hdf5Lock lock(Hdf5Mutex());
  try {
    Open();
  } catch (...) {
    // Closed here, under the lock, rather than by the members' destructors after it.
    Discard();
    throw;
  }
}

void H5File::Open() {
  const std::string temp = temp_.temp_path().string();
  const Where where{temp_.final_path(), guard_.get(), "creating", temp};

  H5PropertyListId file_create(Check(H5Pcreate(H5P_FILE_CREATE), where, "H5Pcreate"));
  // The file creation list is also the root group's: no time stamps there either.
  Check(H5Pset_obj_track_times(file_create.get(), 0), where, "H5Pset_obj_track_times");
  H5PropertyListId file_access(Check(H5Pcreate(H5P_FILE_ACCESS), where, "H5Pcreate"));
  const DriverConfig config{temp_.descriptor(), guard_.get()};
  Check(H5Pset_driver(file_access.get(), Check(GuardedDriverId(), where, "H5FDregister"), &config),
        where, "H5Pset_driver");
  // Closing the file closes everything in it: Commit() never renames a half-closed file.
  Check(H5Pset_fclose_degree(file_access.get(), H5F_CLOSE_STRONG), where, "H5Pset_fclose_degree");
  file_ =
      H5FileId(Check(H5Fcreate(temp.c_str(), H5F_ACC_TRUNC, file_create.get(), file_access.get()),
                     where, "H5Fcreate"));
  RequireNoIoFailure("creating", temp);

  group_create_ = H5PropertyListId(Check(H5Pcreate(H5P_GROUP_CREATE), where, "H5Pcreate"));
  Check(H5Pset_obj_track_times(group_create_.get(), 0), where, "H5Pset_obj_track_times");
  link_create_ = H5PropertyListId(Check(H5Pcreate(H5P_LINK_CREATE), where, "H5Pcreate"));
  Check(H5Pset_char_encoding(link_create_.get(), H5T_CSET_UTF8), where, "H5Pset_char_encoding");
}

H5File::~H5File() {
  Discard();
}

H5File::H5File(H5File&& other) noexcept = default;

H5File& H5File::operator=(H5File&& other) noexcept {
  if (this != &other) {
    Discard();
    temp_ = std::move(other.temp_);
    guard_ = std::move(other.guard_);
    file_ = std::move(other.file_);
    group_create_ = std::move(other.group_create_);
    link_create_ = std::move(other.link_create_);
  }
  return *this;
}

void H5File::Discard() noexcept {
  const Hdf5Lock lock(Hdf5Mutex());
  group_create_ = H5PropertyListId();
  link_create_ = H5PropertyListId();
  if (!file_.valid()) return;
  guard_->diverted = true;  // what the close flushes stays in memory
  if (file_.Close() < 0) {
    // Cannot happen with the guarded driver. If it did, HDF5 would keep the half-closed file and
    // call into the driver again at exit: keep its guard alive rather than leave it dangling.
    (void)guard_.release();
  }
  (void)TakeHdf5ErrorStack();
}

hid_t H5File::RequireUsable(std::string_view action) const {
  if (!file_.valid()) throw std::logic_error("H5File used after Commit, a failed Commit or a move");
  if (guard_->error_number != 0) {
    throw OutputError("cannot write output file '" + final_path().string() +
                      "': " + std::string(action) + ": an earlier " + guard_->failed_call +
                      " failed: " + std::generic_category().message(guard_->error_number));
  }
  return file_.get();
}

void H5File::RequireNoIoFailure(std::string_view action, std::string_view object) const {
  if (guard_->error_number != 0) ThrowIoFailure({final_path(), guard_.get(), action, object});
}

H5GroupId H5File::OpenOrCreateGroup(std::string_view group_path) {
  const hid_t file_id = RequireUsable("creating group");
  const std::vector<std::string> parts = SplitPath(group_path);
  H5GroupId current(Check(H5Gopen2(file_id, "/", H5P_DEFAULT),
                          {final_path(), guard_.get(), "opening group", "/"}, "H5Gopen2"));
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const std::string path = JoinPath(parts, i + 1);
    const Where where{final_path(), guard_.get(), "creating group", path};
    const char* part = parts[i].c_str();
    const htri_t exists = Check(H5Lexists(current.get(), part, H5P_DEFAULT), where, "H5Lexists");
    current =
        H5GroupId(exists > 0 ? Check(H5Gopen2(current.get(), part, H5P_DEFAULT), where, "H5Gopen2")
                             : Check(H5Gcreate2(current.get(), part, link_create_.get(),
                                                group_create_.get(), H5P_DEFAULT),
                                     where, "H5Gcreate2"));
  }
  return current;
}

H5ObjectId H5File::OpenOrCreateObject(std::string_view object_path) {
  const hid_t file_id = RequireUsable("opening object");
  std::vector<std::string> parts = SplitPath(object_path);
  if (parts.empty()) {
    return H5ObjectId(Check(H5Oopen(file_id, "/", H5P_DEFAULT),
                            {final_path(), guard_.get(), "opening object", "/"}, "H5Oopen"));
  }
  const std::string path = JoinPath(parts, parts.size());
  const std::string leaf = parts.back();
  parts.pop_back();
  const H5GroupId parent = OpenOrCreateGroup(JoinPath(parts, parts.size()));
  const Where where{final_path(), guard_.get(), "opening object", path};
  const htri_t exists =
      Check(H5Lexists(parent.get(), leaf.c_str(), H5P_DEFAULT), where, "H5Lexists");
  if (exists > 0) {
    return H5ObjectId(Check(H5Oopen(parent.get(), leaf.c_str(), H5P_DEFAULT), where, "H5Oopen"));
  }
  // A group id is an object id: H5Oclose closes it.
  return H5ObjectId(Check(
      H5Gcreate2(parent.get(), leaf.c_str(), link_create_.get(), group_create_.get(), H5P_DEFAULT),
      {final_path(), guard_.get(), "creating group", path}, "H5Gcreate2"));
}

void H5File::CreateGroup(std::string_view group_path) {
  const Hdf5Lock lock(Hdf5Mutex());
  H5GroupId group = OpenOrCreateGroup(group_path);
  Check(group.Close(), {final_path(), guard_.get(), "creating group", group_path}, "H5Gclose");
  RequireNoIoFailure("creating group", group_path);
}

void H5File::WriteMatrix(std::string_view group_path, std::string_view name, const double* data,
                         std::size_t rows, std::size_t cols, std::string_view units,
                         const std::vector<std::string>& columns) {
  RequireName(name, "dataset");
  RequireColumns(name, cols, columns);
  WriteEncoded(group_path, name,
               EncodeNamed(name, [&] { return EncodedDataset::Matrix(data, rows, cols); }), units,
               columns);
}

void H5File::WriteVector(std::string_view group_path, std::string_view name, const double* data,
                         std::size_t length, std::string_view units, std::string_view column) {
  RequireName(name, "dataset");
  WriteEncoded(group_path, name,
               EncodeNamed(name, [&] { return EncodedDataset::Vector(data, length); }), units,
               {std::string(column)});
}

void H5File::WriteEncoded(std::string_view group_path, std::string_view name,
                          const EncodedDataset& encoded, std::string_view units,
                          const std::vector<std::string>& columns) {
  const Hdf5Lock lock(Hdf5Mutex());
  RequireName(name, "dataset");
  const std::string dataset_name(name);
  RequireColumns(name, encoded.cols(), columns);
  RequireUsable("writing dataset");

  std::vector<std::string> parts = SplitPath(group_path);
  parts.push_back(dataset_name);
  const std::string path = JoinPath(parts, parts.size());
  const Where where{final_path(), guard_.get(), "writing dataset", path};
  const H5GroupId group = OpenOrCreateGroup(group_path);

  const std::size_t rows = encoded.rows();
  const int rank = encoded.as_vector() ? 1 : 2;
  const hsize_t dims[2] = {rows, encoded.cols()};
  const hsize_t max_dims[2] = {rows == 0 ? H5S_UNLIMITED : rows, encoded.cols()};
  const hsize_t chunk[2] = {encoded.rows_per_chunk(), 1};

  H5DataspaceId space(Check(H5Screate_simple(rank, dims, max_dims), where, "H5Screate_simple"));
  H5PropertyListId dataset_create(Check(H5Pcreate(H5P_DATASET_CREATE), where, "H5Pcreate"));
  const hid_t dcpl = dataset_create.get();
  // The filter pipeline readers apply; the chunks were encoded with exactly these filters.
  Check(H5Pset_chunk(dcpl, rank, chunk), where, "H5Pset_chunk");
  Check(H5Pset_shuffle(dcpl), where, "H5Pset_shuffle");
  Check(H5Pset_deflate(dcpl, kDeflateLevel), where, "H5Pset_deflate");
  Check(H5Pset_obj_track_times(dcpl, 0), where, "H5Pset_obj_track_times");

  H5DatasetId dataset(Check(H5Dcreate2(group.get(), dataset_name.c_str(), H5T_IEEE_F64LE,
                                       space.get(), link_create_.get(), dcpl, H5P_DEFAULT),
                            where, "H5Dcreate2"));
  for (std::size_t k = 0; k < encoded.chunks().size(); ++k) {
    const std::vector<unsigned char>& bytes = encoded.chunks()[k];
    const hsize_t offset[2] = {encoded.chunk_first_row(k), encoded.chunk_column(k)};
    // Filter mask 0: every filter of the pipeline was applied to this chunk.
    Check(H5Dwrite_chunk(dataset.get(), H5P_DEFAULT, 0, offset, bytes.size(), bytes.data()), where,
          "H5Dwrite_chunk");
  }
  WriteStringAttribute(dataset.get(), where, "units", units);
  WriteStringArrayAttribute(dataset.get(), where, "columns", columns);
  Check(dataset.Close(), where, "H5Dclose");
  RequireNoIoFailure("writing dataset", path);
}

template <typename Write>
void H5File::SetAttribute(std::string_view object_path, std::string_view name, const Write& write) {
  const Hdf5Lock lock(Hdf5Mutex());
  RequireName(name, "attribute");
  const H5ObjectId object = OpenOrCreateObject(object_path);
  const std::string action = "writing attribute '" + std::string(name) + "' of";
  const std::vector<std::string> parts = SplitPath(object_path);
  const std::string path = JoinPath(parts, parts.size());
  write(object.get(), Where{final_path(), guard_.get(), action, path});
  RequireNoIoFailure(action, path);
}

void H5File::SetStringAttribute(std::string_view object_path, std::string_view name,
                                std::string_view value) {
  SetAttribute(object_path, name, [&](hid_t object, const Where& where) {
    WriteStringAttribute(object, where, name, value);
  });
}

void H5File::SetStringArrayAttribute(std::string_view object_path, std::string_view name,
                                     const std::vector<std::string>& values) {
  SetAttribute(object_path, name, [&](hid_t object, const Where& where) {
    WriteStringArrayAttribute(object, where, name, values);
  });
}

void H5File::SetDoubleAttribute(std::string_view object_path, std::string_view name, double value) {
  SetAttribute(object_path, name, [&](hid_t object, const Where& where) {
    WriteScalarAttribute(object, where, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &value);
  });
}

void H5File::SetInt64Attribute(std::string_view object_path, std::string_view name,
                               std::int64_t value) {
  SetAttribute(object_path, name, [&](hid_t object, const Where& where) {
    WriteScalarAttribute(object, where, name, H5T_STD_I64LE, H5T_NATIVE_INT64, &value);
  });
}

void H5File::Commit() {
  Finish();
  temp_.Commit();
}

void H5File::Finish() {
  const Hdf5Lock lock(Hdf5Mutex());
  if (temp_.finished()) return;
  const hid_t file_id = RequireUsable("committing");
  const Where where{final_path(), guard_.get(), "committing", ""};
  try {
    Check(H5Fflush(file_id, H5F_SCOPE_GLOBAL), where, "H5Fflush");
    RequireNoIoFailure("committing", "");
    group_create_ = H5PropertyListId();
    link_create_ = H5PropertyListId();
    if (file_.Close() < 0) {
      // See Discard: HDF5 may call into the driver again, so its guard must stay valid.
      const IoGuard* kept = guard_.release();
      ThrowHdf5({final_path(), kept, "committing", ""}, "H5Fclose");
    }
    RequireNoIoFailure("committing", "");
    temp_.Finish();
  } catch (...) {
    Discard();
    throw;
  }
}

bool Hdf5LibraryIsThreadSafe() {
  const Hdf5Lock lock(Hdf5Mutex());
  hbool_t threadsafe = false;
  if (H5is_library_threadsafe(&threadsafe) < 0) return false;
  return threadsafe > 0;
}

std::string CheckTraceFile(const std::filesystem::path& path,
                           const std::vector<std::string>& groups) {
  const Hdf5Lock lock(Hdf5Mutex());
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return "missing";
  H5FileId file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT));
  if (!file.valid()) return "cannot open it as an HDF5 file: " + TakeHdf5ErrorStack();
  for (const std::string& group : groups) {
    // Each link of the path in turn: H5Lexists needs the parents to exist.
    std::string prefix;
    std::size_t start = 1;
    while (start <= group.size()) {
      const std::size_t slash = group.find('/', start);
      prefix = group.substr(0, slash);
      if (H5Lexists(file.get(), prefix.c_str(), H5P_DEFAULT) <= 0) {
        (void)TakeHdf5ErrorStack();
        return "no group " + group;
      }
      if (slash == std::string::npos) break;
      start = slash + 1;
    }
  }
  return "";
}

}  // namespace cranebench
