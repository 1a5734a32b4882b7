file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
cranebench_library(cranebench_controllers SOURCES ${sources} PUBLIC_LIBS cranebench_core cranebench_plant
                   PRIVATE_LIBS ${CMAKE_DL_LIBS})
# The public C interface of a law (include/cranebench/law.h): the loader implements it, and the
# rooms above pass its structs on.
target_include_directories(cranebench_controllers PUBLIC ${PROJECT_SOURCE_DIR}/include)
# The installed laws folder of the configured prefix and the build tree's (laws/CMakeLists.txt),
# searched after CRANEBENCH_LAW_PATH and the folder beside the running executable
# (controllers/plugin_law.hpp).
target_compile_definitions(cranebench_controllers PRIVATE
  CRANEBENCH_INSTALLED_LAW_DIR="${CMAKE_INSTALL_PREFIX}/lib/cranebench/laws"
  CRANEBENCH_BUILD_LAW_DIR="${PROJECT_BINARY_DIR}/lib/cranebench/laws")
