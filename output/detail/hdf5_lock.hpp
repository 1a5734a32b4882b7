// The process-wide lock held around every HDF5 call of the output layer (h5_writer.hpp, THREAD
// SAFETY: needed with a libhdf5 built without thread safety, and it keeps a failed call and the
// error stack it left together). Private to output/*.cpp.
#pragma once

#include <mutex>

namespace cranebench {

// A thread's first lock also switches off HDF5's automatic printing of error stacks, which the
// thread-safe build keeps per thread: so no thread (a worker, the completion thread) ever prints
// HDF5-DIAG; the errors are reported through TakeHdf5ErrorStack. Recursive: public members of
// H5File call each other.
class Hdf5Lock {
 public:
  Hdf5Lock();

 private:
  std::lock_guard<std::recursive_mutex> lock_;
};

}  // namespace cranebench
