# The output layer: atomic files and the output commit, the folder lock, HDF5 traces, the metrics
# files and the sweep's point store. libdeflate encodes the trace chunks (zlib format, decoded by
# HDF5's own deflate filter); Debian's libdeflate-dev 1.14 ships a pkg-config file and no CMake
# package.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBDEFLATE REQUIRED IMPORTED_TARGET libdeflate)

file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
cranebench_library(cranebench_output SOURCES ${sources}
  PUBLIC_LIBS cranebench_core cranebench_json cranebench_sim cranebench_scenarios nlohmann_json::nlohmann_json
              HDF5::HDF5
  PRIVATE_LIBS PkgConfig::LIBDEFLATE)
