# The io layer: scenario/gain-set JSON in, HDF5 traces and metrics files out.
# libdeflate encodes the trace chunks (zlib format, decoded by HDF5's own deflate filter); Debian's
# libdeflate-dev 1.14 ships a pkg-config file and no CMake package.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBDEFLATE REQUIRED IMPORTED_TARGET libdeflate)
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
cranebench_library(cranebench_io SOURCES ${sources}
  PUBLIC_LIBS cranebench_controllers nlohmann_json::nlohmann_json HDF5::HDF5 PkgConfig::LIBDEFLATE
  DEFINITIONS CRANEBENCH_VERSION="${PROJECT_VERSION}" CRANEBENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
