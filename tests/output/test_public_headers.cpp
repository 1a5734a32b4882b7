// The output layer's public headers keep <hdf5.h> out of their users' builds (cranebench_output
// links HDF5 PRIVATE): this translation unit includes only them, and does not compile if one of
// them pulls HDF5 in. The HDF5 identifiers live in output/detail/ and h5_writer.cpp.
#include "output/h5_writer.hpp"
#include "output/hdf5_errors.hpp"
#include "output/run_outputs.hpp"
#include "output/sweep_store.hpp"
#include "output/trace_encoding.hpp"

#ifdef H5_VERS_MAJOR
#error "a public header of output/ includes <hdf5.h>"
#endif
