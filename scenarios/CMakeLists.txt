# The input layer: scenario, gain-set and sweep files (JSON, extends, --set) read into the
# simulator's structs. No HDF5 and no output here.
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/reader/*.cpp)
cranebench_library(cranebench_scenarios FOLDER scenarios/reader SOURCES ${sources}
  PUBLIC_LIBS cranebench_core cranebench_json cranebench_plant cranebench_controllers cranebench_sim nlohmann_json::nlohmann_json
  DEFINITIONS CRANEBENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Where an installed binary finds these files (reader/shipped_data.cpp): the data folder relative
# to the bin folder of the install (packaging/CMakeLists.txt installs them there), whatever the
# prefix: "../share/cranebench" with GNUInstallDirs' defaults.
file(RELATIVE_PATH install_data_relative "${CMAKE_INSTALL_FULL_BINDIR}"
     "${CMAKE_INSTALL_FULL_DATADIR}/cranebench")
target_compile_definitions(cranebench_scenarios
  PRIVATE CRANEBENCH_INSTALL_DATA_RELATIVE="${install_data_relative}")
