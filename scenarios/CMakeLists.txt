# The input layer: scenario, gain-set and sweep files (JSON, extends, --set) read into the
# simulator's structs. No HDF5 and no output here.
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/reader/*.cpp)
cranebench_library(cranebench_scenarios SOURCES ${sources}
  PUBLIC_LIBS cranebench_sim nlohmann_json::nlohmann_json
  DEFINITIONS CRANEBENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
