#include "output/h5_writer.hpp"

#include <hdf5.h>

#include <algorithm>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <system_error>

#include "core/error.hpp"
#include "output/detail/guarded_driver.hpp"
#include "output/detail/hdf5_handles.hpp"
#include "output/detail/hdf5_lock.hpp"
#include "output/hdf5_errors.hpp"

namespace cranebench {
namespace h5_detail {

// The HDF5 side of an H5File, out of the public header. Declaration order matters: the guard
// outlives the HDF5 file that reports into it (and H5File closes the file before its
// TemporaryOutputFile removes the temporary).
struct H5FileState {
  explicit H5FileState(std::filesystem::path final_path_for_messages)
      : final_path(std::move(final_path_for_messages)), guard(std::make_unique<IoGuard>()) {}

  // Throws std::logic_error when closed, OutputError after an I/O failure.
  hid_t RequireUsable(std::string_view action) const;
  // Throws OutputError if the driver recorded an I/O failure during `action` on `object`.
  void RequireNoIoFailure(std::string_view action, std::string_view object) const;
  H5GroupId OpenOrCreateGroup(std::string_view group_path);
  H5ObjectId OpenOrCreateObject(std::string_view object_path);

  std::filesystem::path final_path;  // H5File's, named by every message
  std::unique_ptr<IoGuard> guard;
  H5FileId file;
  H5PropertyListId group_create;  // gcpl of every group: no time tracking
  H5PropertyListId link_create;   // lcpl of every group and dataset: UTF-8 names
};

}  // namespace h5_detail

namespace {

using h5_detail::H5FileState;
using h5_detail::IoGuard;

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
  const Hdf5Lock lock;
  RequireFilter(final_path, H5Z_FILTER_SHUFFLE, "shuffle");
  RequireFilter(final_path, H5Z_FILTER_DEFLATE, "deflate");
  return final_path;
}

}  // namespace

namespace h5_detail {

hid_t H5FileState::RequireUsable(std::string_view action) const {
  if (!file.valid()) throw std::logic_error("H5File used after Commit, a failed Commit or a move");
  if (guard->error_number != 0) {
    throw OutputError("cannot write output file '" + final_path.string() +
                      "': " + std::string(action) + ": an earlier " + guard->failed_call +
                      " failed: " + std::generic_category().message(guard->error_number));
  }
  return file.get();
}

void H5FileState::RequireNoIoFailure(std::string_view action, std::string_view object) const {
  if (guard->error_number != 0) ThrowIoFailure({final_path, guard.get(), action, object});
}

H5GroupId H5FileState::OpenOrCreateGroup(std::string_view group_path) {
  const hid_t file_id = RequireUsable("creating group");
  const std::vector<std::string> parts = SplitPath(group_path);
  H5GroupId current(Check(H5Gopen2(file_id, "/", H5P_DEFAULT),
                          {final_path, guard.get(), "opening group", "/"}, "H5Gopen2"));
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const std::string path = JoinPath(parts, i + 1);
    const Where where{final_path, guard.get(), "creating group", path};
    const char* part = parts[i].c_str();
    const htri_t exists = Check(H5Lexists(current.get(), part, H5P_DEFAULT), where, "H5Lexists");
    current =
        H5GroupId(exists > 0 ? Check(H5Gopen2(current.get(), part, H5P_DEFAULT), where, "H5Gopen2")
                             : Check(H5Gcreate2(current.get(), part, link_create.get(),
                                                group_create.get(), H5P_DEFAULT),
                                     where, "H5Gcreate2"));
  }
  return current;
}

H5ObjectId H5FileState::OpenOrCreateObject(std::string_view object_path) {
  const hid_t file_id = RequireUsable("opening object");
  std::vector<std::string> parts = SplitPath(object_path);
  if (parts.empty()) {
    return H5ObjectId(Check(H5Oopen(file_id, "/", H5P_DEFAULT),
                            {final_path, guard.get(), "opening object", "/"}, "H5Oopen"));
  }
  const std::string path = JoinPath(parts, parts.size());
  const std::string leaf = parts.back();
  parts.pop_back();
  const H5GroupId parent = OpenOrCreateGroup(JoinPath(parts, parts.size()));
  const Where where{final_path, guard.get(), "opening object", path};
  const htri_t exists =
      Check(H5Lexists(parent.get(), leaf.c_str(), H5P_DEFAULT), where, "H5Lexists");
  if (exists > 0) {
    return H5ObjectId(Check(H5Oopen(parent.get(), leaf.c_str(), H5P_DEFAULT), where, "H5Oopen"));
  }
  // A group id is an object id: H5Oclose closes it.
  return H5ObjectId(Check(
      H5Gcreate2(parent.get(), leaf.c_str(), link_create.get(), group_create.get(), H5P_DEFAULT),
      {final_path, guard.get(), "creating group", path}, "H5Gcreate2"));
}

}  // namespace h5_detail

H5File::H5File(std::filesystem::path final_path)
    : temp_(PrepareHdf5(std::move(final_path))),
      state_(std::make_unique<H5FileState>(temp_.final_path())) {
  const Hdf5Lock lock;
  try {
    Open();
  } catch (...) {
    // Closed here, under the lock, rather than by the members' destructors after it.
    Discard();
    throw;
  }
}

void H5File::Open() {
  H5FileState& state = *state_;
  const std::string temp = temp_.temp_path().string();
  const Where where{temp_.final_path(), state.guard.get(), "creating", temp};

  H5PropertyListId file_create(Check(H5Pcreate(H5P_FILE_CREATE), where, "H5Pcreate"));
  // The file creation list is also the root group's: no time stamps there either.
  Check(H5Pset_obj_track_times(file_create.get(), 0), where, "H5Pset_obj_track_times");
  H5PropertyListId file_access(Check(H5Pcreate(H5P_FILE_ACCESS), where, "H5Pcreate"));
  const h5_detail::DriverConfig config{temp_.descriptor(), state.guard.get()};
  Check(H5Pset_driver(file_access.get(), Check(h5_detail::GuardedDriverId(), where, "H5FDregister"),
                      &config),
        where, "H5Pset_driver");
  // Closing the file closes everything in it: Commit() never renames a half-closed file.
  Check(H5Pset_fclose_degree(file_access.get(), H5F_CLOSE_STRONG), where, "H5Pset_fclose_degree");
  state.file =
      H5FileId(Check(H5Fcreate(temp.c_str(), H5F_ACC_TRUNC, file_create.get(), file_access.get()),
                     where, "H5Fcreate"));
  state.RequireNoIoFailure("creating", temp);

  state.group_create = H5PropertyListId(Check(H5Pcreate(H5P_GROUP_CREATE), where, "H5Pcreate"));
  Check(H5Pset_obj_track_times(state.group_create.get(), 0), where, "H5Pset_obj_track_times");
  state.link_create = H5PropertyListId(Check(H5Pcreate(H5P_LINK_CREATE), where, "H5Pcreate"));
  Check(H5Pset_char_encoding(state.link_create.get(), H5T_CSET_UTF8), where,
        "H5Pset_char_encoding");
}

H5File::~H5File() {
  Discard();
}

H5File::H5File(H5File&& other) noexcept = default;

H5File& H5File::operator=(H5File&& other) noexcept {
  if (this != &other) {
    Discard();
    temp_ = std::move(other.temp_);
    state_ = std::move(other.state_);
  }
  return *this;
}

void H5File::Discard() noexcept {
  if (!state_) return;  // moved from
  const Hdf5Lock lock;
  state_->group_create = H5PropertyListId();
  state_->link_create = H5PropertyListId();
  if (!state_->file.valid()) return;
  state_->guard->diverted = true;  // what the close flushes stays in memory
  if (state_->file.Close() < 0) {
    // Cannot happen with the guarded driver. If it did, HDF5 would keep the half-closed file and
    // call into the driver again at exit: keep its guard alive rather than leave it dangling.
    (void)state_->guard.release();
  }
  (void)TakeHdf5ErrorStack();
}

H5FileState& H5File::State() const {
  if (!state_) throw std::logic_error("H5File used after Commit, a failed Commit or a move");
  return *state_;
}

void H5File::CreateGroup(std::string_view group_path) {
  const Hdf5Lock lock;
  H5FileState& state = State();
  H5GroupId group = state.OpenOrCreateGroup(group_path);
  Check(group.Close(), {final_path(), state.guard.get(), "creating group", group_path}, "H5Gclose");
  state.RequireNoIoFailure("creating group", group_path);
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
  const Hdf5Lock lock;
  RequireName(name, "dataset");
  const std::string dataset_name(name);
  RequireColumns(name, encoded.cols(), columns);
  H5FileState& state = State();
  state.RequireUsable("writing dataset");

  std::vector<std::string> parts = SplitPath(group_path);
  parts.push_back(dataset_name);
  const std::string path = JoinPath(parts, parts.size());
  const Where where{final_path(), state.guard.get(), "writing dataset", path};
  const H5GroupId group = state.OpenOrCreateGroup(group_path);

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
  Check(H5Pset_deflate(dcpl, kTraceDeflateLevel), where, "H5Pset_deflate");
  Check(H5Pset_obj_track_times(dcpl, 0), where, "H5Pset_obj_track_times");

  H5DatasetId dataset(Check(H5Dcreate2(group.get(), dataset_name.c_str(), H5T_IEEE_F64LE,
                                       space.get(), state.link_create.get(), dcpl, H5P_DEFAULT),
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
  state.RequireNoIoFailure("writing dataset", path);
}

template <typename Write>
void H5File::SetAttribute(std::string_view object_path, std::string_view name, const Write& write) {
  const Hdf5Lock lock;
  RequireName(name, "attribute");
  H5FileState& state = State();
  const H5ObjectId object = state.OpenOrCreateObject(object_path);
  const std::string action = "writing attribute '" + std::string(name) + "' of";
  const std::vector<std::string> parts = SplitPath(object_path);
  const std::string path = JoinPath(parts, parts.size());
  write(object.get(), Where{final_path(), state.guard.get(), action, path});
  state.RequireNoIoFailure(action, path);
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
  const Hdf5Lock lock;
  if (temp_.finished()) return;
  H5FileState& state = State();
  const hid_t file_id = state.RequireUsable("committing");
  const Where where{final_path(), state.guard.get(), "committing", ""};
  try {
    Check(H5Fflush(file_id, H5F_SCOPE_GLOBAL), where, "H5Fflush");
    state.RequireNoIoFailure("committing", "");
    state.group_create = H5PropertyListId();
    state.link_create = H5PropertyListId();
    if (state.file.Close() < 0) {
      // See Discard: HDF5 may call into the driver again, so its guard must stay valid.
      const IoGuard* kept = state.guard.release();
      ThrowHdf5({final_path(), kept, "committing", ""}, "H5Fclose");
    }
    state.RequireNoIoFailure("committing", "");
    temp_.Finish();
  } catch (...) {
    Discard();
    throw;
  }
}

bool Hdf5LibraryIsThreadSafe() {
  const Hdf5Lock lock;
  hbool_t threadsafe = false;
  if (H5is_library_threadsafe(&threadsafe) < 0) return false;
  return threadsafe > 0;
}

std::string CheckTraceFile(const std::filesystem::path& path,
                           const std::vector<std::string>& groups) {
  const Hdf5Lock lock;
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
