# The output layer: atomic files and the output commit, the folder lock, HDF5 traces, the metrics
# files and the sweep's point store. libdeflate encodes the trace chunks (zlib format, decoded by
# HDF5's own deflate filter); Debian's libdeflate-dev 1.14 ships a pkg-config file and no CMake
# package. HDF5 is PRIVATE: no public header of this layer includes <hdf5.h> (the HDF5 identifiers
# live behind H5File's pointer and in output/detail/); code that calls HDF5 itself links it.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBDEFLATE REQUIRED IMPORTED_TARGET libdeflate)

file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
cranebench_library(cranebench_output SOURCES ${sources}
  PUBLIC_LIBS cranebench_core cranebench_json cranebench_sim cranebench_scenarios
              nlohmann_json::nlohmann_json
  PRIVATE_LIBS HDF5::HDF5 PkgConfig::LIBDEFLATE)
