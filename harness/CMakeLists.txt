# The harness: the regression gate (check), the runners that turn scenarios into outputs
# (batch: `run`, `sweep`, `merge`) and the gain search above them (tune: `tune`).
file(GLOB check_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/check/*.cpp)
cranebench_library(cranebench_check FOLDER harness/check SOURCES ${check_sources}
  PUBLIC_LIBS cranebench_core cranebench_json nlohmann_json::nlohmann_json)

file(GLOB batch_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/batch/*.cpp)
cranebench_library(cranebench_batch FOLDER harness/batch SOURCES ${batch_sources}
  PUBLIC_LIBS cranebench_core cranebench_json cranebench_scenarios cranebench_output)

# `cranebench tune` searches gains with Debian's NLopt (libnlopt-cxx-dev: nlopt.hpp and the CMake
# package NLopt::nlopt); only this library sees it.
find_package(NLopt 2.7 REQUIRED)
file(GLOB tune_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tune/*.cpp)
cranebench_library(cranebench_tune FOLDER harness/tune SOURCES ${tune_sources}
  PUBLIC_LIBS cranebench_core cranebench_json cranebench_scenarios cranebench_output cranebench_batch
  PRIVATE_LIBS NLopt::nlopt)
