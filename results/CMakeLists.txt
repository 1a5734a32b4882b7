# The output layer (results/output: atomic files, HDF5 traces, metrics and sweep files), the
# regression gate (results/check), the runners that turn scenarios into outputs
# (results/batch: `run`, `sweep`, `merge`) and the gain search above them (results/tune: `tune`).
# libdeflate encodes the trace chunks (zlib format, decoded by HDF5's own deflate filter); Debian's
# libdeflate-dev 1.14 ships a pkg-config file and no CMake package.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBDEFLATE REQUIRED IMPORTED_TARGET libdeflate)

file(GLOB output_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/output/*.cpp)
cranebench_library(cranebench_output SOURCES ${output_sources}
  PUBLIC_LIBS cranebench_sim nlohmann_json::nlohmann_json HDF5::HDF5
  PRIVATE_LIBS PkgConfig::LIBDEFLATE)

file(GLOB check_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/check/*.cpp)
cranebench_library(cranebench_check SOURCES ${check_sources}
  PUBLIC_LIBS cranebench_scenarios nlohmann_json::nlohmann_json)

file(GLOB batch_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/batch/*.cpp)
cranebench_library(cranebench_batch SOURCES ${batch_sources}
  PUBLIC_LIBS cranebench_scenarios cranebench_output)

# `cranebench tune` searches gains with Debian's NLopt (libnlopt-cxx-dev: nlopt.hpp and the CMake
# package NLopt::nlopt); only this library sees it.
find_package(NLopt 2.7 REQUIRED)
file(GLOB tune_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tune/*.cpp)
cranebench_library(cranebench_tune SOURCES ${tune_sources}
  PUBLIC_LIBS cranebench_batch
  PRIVATE_LIBS NLopt::nlopt)
