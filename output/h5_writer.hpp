// HDF5 trace output (docs/design.md#outputs): one file per invocation,
// /runs/<scenario>/<controller>/ groups holding chunked, shuffle + deflate compressed double
// datasets with `units` and `columns` attributes, and run attributes (status, resolved scenario
// JSON, solver statistics, ...).
//
// Layout, chosen so that readers (h5py, h5dump, MATLAB) see natural types:
//   - datasets are IEEE little-endian doubles, row-major. WriteMatrix gives a 2-D rows×cols
//     dataset (also when cols == 1), WriteVector a 1-D one (time vectors such as `t`): the caller
//     chooses the shape, it is never inferred from the data;
//   - chunks of one column × at most 65536 rows (≤ 512 KiB, which fits HDF5's default 1 MiB
//     chunk cache), the rows split evenly over the fewest such chunks (100001 rows: 2 chunks of
//     50001, not 65536 + 34465 padded to 65536): a chunk holds one signal, whose shuffled sign and
//     exponent bytes deflate far better than those of several interleaved ones. Filters shuffle,
//     then deflate level 1. An empty dataset (rows == 0) gets one-row chunks and an unlimited row
//     dimension, since HDF5 rejects zero-sized chunks;
//   - the chunks are encoded outside HDF5 (EncodedDataset, trace_encoding.hpp: the same byte
//     shuffle as HDF5's filter, then a zlib-format stream, which HDF5's deflate filter and every
//     other zlib inflater decode: the shuffled byte planes that look incompressible (the low
//     mantissa bytes, by a sampled entropy estimate) go into stored blocks, the others are
//     deflated by libdeflate) and stored with H5Dwrite_chunk, so that the costly part runs on any
//     thread and the serialized HDF5 work per dataset is a few small metadata writes;
//   - every string (attribute values, `columns` elements) is a variable-length UTF-8 string, which
//     h5py reads as `str` (a string array as a list of `str`), of any length (the resolved scenario
//     JSON). A string is stored up to its first NUL byte;
//   - object modification times are not recorded (H5Pset_obj_track_times(..., 0)), so the same
//     calls in the same order give a byte-identical file.
//
// Atomicity: the file is written as "<final>.tmp.<pid>.<n>" in the final directory (see
// atomic_file.hpp); Commit() flushes, closes, fsyncs and renames it. Destroying an uncommitted
// H5File (an exception unwinding) discards it and removes the temporary: no partial file ever
// appears under the final name. A crash leaves at most the "*.tmp.*" file.
//
// I/O failures (disk full, quota, EIO): HDF5 1.10 does not survive a failed write during a flush
// or close: its metadata cache is left inconsistent, the file can never be closed, and the process
// crashes in HDF5's atexit handler. So the file goes through a small private driver
// (output/detail/guarded_driver.hpp: sec2-like, same feature flags, hence the same bytes) that
// never reports an I/O error to HDF5: it records the first failing call and errno, and from then on
// keeps writes in memory (reads see them), so HDF5 stays consistent and the file can be discarded
// cleanly. H5File checks the record after every call and throws OutputError with the OS reason; all
// later calls on that H5File are refused.
//
// Errors: every HDF5 call is checked. HDF5's automatic error printing to stderr is switched off
// (H5Eset_auto2 on the default error stack) on each thread before its first HDF5 call here: the
// thread-safe build keeps that setting per thread (hdf5_errors.hpp). Messages name the final path,
// what was being done and why, e.g.:
//   cannot create output file 'out/traces.h5': Permission denied
//   cannot write output file 'out/traces.h5': writing dataset '/runs/harsh/asmc/q': write failed:
//     No space left on device
//   cannot write output file 'out/traces.h5': writing dataset '/runs/harsh/asmc/q': H5Dcreate2
//     failed: unable to create dataset: H5L__link_cb(): name already exists
// Misuse by the caller (null data, column count mismatch, bad names) throws std::invalid_argument;
// use after Commit or a move throws std::logic_error.
//
// THREAD SAFETY: Debian 12's libhdf5 (1.10.8, libhdf5-dev, the "serial" flavour, i.e. without
// MPI) is built thread-safe: its headers define H5_HAVE_THREADSAFE and H5is_library_threadsafe
// reports true, so HDF5 serializes its own API calls. Hdf5LibraryIsThreadSafe() asks the linked
// library, and a test checks that it agrees with the headers this was compiled against. Every HDF5
// call of the output layer (H5File's members, hdf5_errors.hpp) holds one process-wide lock
// (output/detail/hdf5_lock.hpp) all the same: a build without thread safety (HDF5's default, as on
// other distributions) needs it, and with it the call sequences of the layer (a failed call, then
// the error stack it left) never interleave with another thread's. So different H5File objects may
// be used on different threads (one H5File by one thread at a time). EncodedDataset calls no HDF5
// function: encode on any number of threads, then write on one.
//
// <hdf5.h> stays out of this header (and of every header a user of the output layer includes):
// the HDF5 identifiers of an H5File live in h5_detail::H5FileState, defined in h5_writer.cpp;
// the RAII handles (output/detail/hdf5_handles.hpp), the driver and the lock are private headers.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "output/atomic_file.hpp"
#include "output/trace_encoding.hpp"

namespace cranebench {

// Why `path` is not a complete trace file holding every group of `groups` ("/runs/harsh/
// proposed-asmc"): "cannot open it as an HDF5 file: ...", "no group /runs/...", or "" when it is.
std::string CheckTraceFile(const std::filesystem::path& path,
                           const std::vector<std::string>& groups);

// What the linked libhdf5 says of itself (H5is_library_threadsafe).
bool Hdf5LibraryIsThreadSafe();

namespace h5_detail {
struct H5FileState;  // the HDF5 identifiers and the I/O failure record of an H5File (h5_writer.cpp)
}

// One HDF5 output file under construction. Group and object paths are absolute or relative to
// the root ("/runs/harsh/proposed-asmc" == "runs/harsh/proposed-asmc"); "/" is the root group.
// Groups are created on demand, with all missing parents. Move-only.
class H5File {
 public:
  // Checks that the shuffle and deflate filters can encode, then creates the temporary file.
  // Throws OutputError "cannot create output file '<final_path>': <reason>" (e.g. "Permission
  // denied", "No such file or directory") before any HDF5 object is written.
  explicit H5File(std::filesystem::path final_path);
  // Uncommitted: discards the HDF5 file without writing more to disk, removes the temporary.
  ~H5File();

  H5File(H5File&& other) noexcept;
  H5File& operator=(H5File&& other) noexcept;
  H5File(const H5File&) = delete;
  H5File& operator=(const H5File&) = delete;

  const std::filesystem::path& final_path() const { return temp_.final_path(); }
  // Where the data is written until Commit(); empty afterwards.
  const std::filesystem::path& temp_path() const { return temp_.temp_path(); }
  bool committed() const { return temp_.committed(); }

  // Creates the group and any missing parents; an existing group is left as it is.
  void CreateGroup(std::string_view group_path);

  // Row-major `rows`×`cols` doubles (data[r * cols + c]) as the 2-D dataset `name` in
  // `group_path` (created if missing). columns.size() must equal cols (≥ 1) and names each column.
  // `units` is one string for the whole dataset, e.g. "m, m, rad, rad" or "s". data may be null
  // iff rows == 0. No object of that name may exist yet.
  void WriteMatrix(std::string_view group_path, std::string_view name, const double* data,
                   std::size_t rows, std::size_t cols, std::string_view units,
                   const std::vector<std::string>& columns);

  // `length` doubles as a 1-D dataset; its `columns` attribute is the one-element array {column}.
  void WriteVector(std::string_view group_path, std::string_view name, const double* data,
                   std::size_t length, std::string_view units, std::string_view column);

  // The same dataset from values encoded beforehand (WriteMatrix and WriteVector encode, then
  // call this): creates it with the layout's chunking and filters and stores every chunk as it is
  // (H5Dwrite_chunk), then the `units` and `columns` attributes. columns.size() must equal
  // encoded.cols().
  void WriteEncoded(std::string_view group_path, std::string_view name,
                    const EncodedDataset& encoded, std::string_view units,
                    const std::vector<std::string>& columns);

  // Attributes on the object at `object_path`: an existing group or dataset, or else a group that
  // is created. An existing attribute of the same name is replaced.
  void SetStringAttribute(std::string_view object_path, std::string_view name,
                          std::string_view value);
  void SetDoubleAttribute(std::string_view object_path, std::string_view name, double value);
  void SetInt64Attribute(std::string_view object_path, std::string_view name, std::int64_t value);
  void SetStringArrayAttribute(std::string_view object_path, std::string_view name,
                               const std::vector<std::string>& values);

  // Flush, close, fsync, rename to final_path(). After an OutputError the file is discarded; the
  // destructor removes the temporary.
  void Commit();
  // Commit() without the rename, for OutputCommit (output_commit.hpp): the complete file stays
  // under temp_path(); temporary() hands it to the commit.
  void Finish();
  TemporaryOutputFile& temporary() { return temp_; }

 private:
  // Throws std::logic_error when moved from (the state's RequireUsable covers a closed file).
  h5_detail::H5FileState& State() const;
  // Opens or creates the object, then calls write(object id, error context) for attribute `name`.
  template <typename Write>
  void SetAttribute(std::string_view object_path, std::string_view name, const Write& write);
  // Creates the temporary HDF5 file and the property lists (the constructor's work).
  void Open();
  // Closes the HDF5 file with all further writes kept in memory, so nothing more reaches the
  // temporary (which the destructor removes).
  void Discard() noexcept;

  // Declaration order matters: the HDF5 file (in state_) is closed before temp_ removes the
  // temporary. Null when moved from.
  TemporaryOutputFile temp_;
  std::unique_ptr<h5_detail::H5FileState> state_;
};

}  // namespace cranebench
