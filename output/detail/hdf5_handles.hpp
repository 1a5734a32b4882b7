// Move-only RAII owners of HDF5 identifiers (SUNDIALS and HDF5 handles are RAII: STYLE.md).
//
// Private to the output layer: no header that a user of output/ includes (h5_writer.hpp,
// run_outputs.hpp, sweep_store.hpp) includes this one, so <hdf5.h> stays out of their builds.
// It is included by output/*.cpp and by the tests and the bench that read trace files back with
// HDF5's C API; those link HDF5::HDF5 themselves.
#pragma once

#include <hdf5.h>

#include <utility>

namespace cranebench {

// Move-only owner of one HDF5 identifier, closed with the function of its kind. The destructor
// ignores the close result; call Close() where a failure matters.
template <typename Closer>
class H5Id {
 public:
  H5Id() noexcept = default;
  explicit H5Id(hid_t id) noexcept : id_(id) {}
  ~H5Id() { (void)Close(); }

  H5Id(H5Id&& other) noexcept : id_(std::exchange(other.id_, H5I_INVALID_HID)) {}
  H5Id& operator=(H5Id&& other) noexcept {
    if (this != &other) {
      (void)Close();
      id_ = std::exchange(other.id_, H5I_INVALID_HID);
    }
    return *this;
  }
  H5Id(const H5Id&) = delete;
  H5Id& operator=(const H5Id&) = delete;

  hid_t get() const noexcept { return id_; }
  bool valid() const noexcept { return id_ >= 0; }
  explicit operator bool() const noexcept { return valid(); }

  // Gives up ownership without closing.
  hid_t release() noexcept { return std::exchange(id_, H5I_INVALID_HID); }

  // Closes now; returns the H5*close result (0 when nothing was held). The id is invalid
  // afterwards whatever the result.
  herr_t Close() noexcept {
    if (id_ < 0) return 0;
    return Closer::Close(std::exchange(id_, H5I_INVALID_HID));
  }

 private:
  hid_t id_ = H5I_INVALID_HID;
};

namespace h5_closers {
struct File {
  static herr_t Close(hid_t id) { return H5Fclose(id); }
};
struct Group {
  static herr_t Close(hid_t id) { return H5Gclose(id); }
};
struct Dataset {
  static herr_t Close(hid_t id) { return H5Dclose(id); }
};
struct Dataspace {
  static herr_t Close(hid_t id) { return H5Sclose(id); }
};
struct PropertyList {
  static herr_t Close(hid_t id) { return H5Pclose(id); }
};
struct Attribute {
  static herr_t Close(hid_t id) { return H5Aclose(id); }
};
struct Datatype {
  static herr_t Close(hid_t id) { return H5Tclose(id); }
};
// Any object opened with H5Oopen (group, dataset or named datatype).
struct Object {
  static herr_t Close(hid_t id) { return H5Oclose(id); }
};
}  // namespace h5_closers

using H5FileId = H5Id<h5_closers::File>;
using H5GroupId = H5Id<h5_closers::Group>;
using H5DatasetId = H5Id<h5_closers::Dataset>;
using H5DataspaceId = H5Id<h5_closers::Dataspace>;
using H5PropertyListId = H5Id<h5_closers::PropertyList>;
using H5AttributeId = H5Id<h5_closers::Attribute>;
using H5DatatypeId = H5Id<h5_closers::Datatype>;
using H5ObjectId = H5Id<h5_closers::Object>;

}  // namespace cranebench
