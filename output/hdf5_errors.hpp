// HDF5's error stack, read and silenced (h5_writer.hpp, "Errors" and THREAD SAFETY). No HDF5
// type appears here: code that never calls HDF5 itself may include it.
#pragma once

#include <string>

namespace cranebench {

// Switches off HDF5's automatic printing of error stacks on the default stack, for the calling
// thread (the thread-safe build keeps it per thread). Every HDF5 call of the output layer does it
// for its thread; code reading files back with the C API on another thread may call it too.
void DisableHdf5ErrorPrinting();

// Summarizes the current default error stack, then clears it: the outermost entry (what the API
// call failed to do) and the innermost one (why), e.g. "unable to create dataset:
// H5L__link_cb(): name already exists". Empty when the stack is empty.
std::string TakeHdf5ErrorStack();

}  // namespace cranebench
