cmake_minimum_required(VERSION 3.25)
project(cranebench VERSION 0.1.0 LANGUAGES C CXX)

# Release by default: the harness is a benchmark tool, a Debug build times nothing useful.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Install layout (bin/, share/cranebench, share/doc/cranebench, share/man, include/cranebench,
# lib/cmake/cranebench, lib/cranebench/laws): packaging/CMakeLists.txt.
include(GNUInstallDirs)

option(CRANEBENCH_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(CRANEBENCH_TSAN "Build with ThreadSanitizer" OFF)
option(CRANEBENCH_BUILD_BENCH "Build the Google Benchmark targets" ON)
option(CRANEBENCH_BUILD_TESTS "Build the GoogleTest suite" ON)
option(CRANEBENCH_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; ASan + UBSan)" OFF)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(SUNDIALS 6 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
# HDF5 1.10 on Debian ships no CMake config file: FindHDF5 provides HDF5::HDF5.
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(Threads REQUIRED)

# Warnings and sanitizers apply to our targets only, through this interface library.
add_library(cranebench_options INTERFACE)
target_compile_options(cranebench_options INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                                                    -Wconversion -Wno-sign-conversion
                                                    # GCC 12 false positive on std::string + (PR 105329)
                                                    $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
if(CRANEBENCH_SANITIZE)
  target_compile_options(cranebench_options INTERFACE -fsanitize=address,undefined
                                                      -fno-omit-frame-pointer -fno-sanitize-recover=all)
  target_link_options(cranebench_options INTERFACE -fsanitize=address,undefined)
endif()
if(CRANEBENCH_TSAN)
  target_compile_options(cranebench_options INTERFACE -fsanitize=thread -fno-omit-frame-pointer)
  target_link_options(cranebench_options INTERFACE -fsanitize=thread)
endif()

# One library per folder. Each exports an include root of its own that holds its folder alone
# (a link in the build tree, include-roots/<target>/<folder> -> the source folder), so
# `#include "<folder>/..."` compiles only in a target that links that folder's library: an include
# of a layer the target does not link, or of one above it, fails to build. tests/layers checks the
# rest (which layer may include which, private headers, links equal to includes).
function(cranebench_include_root target folder)
  set(root ${PROJECT_BINARY_DIR}/include-roots/${target})
  get_filename_component(parent ${root}/${folder} DIRECTORY)
  file(MAKE_DIRECTORY ${parent})
  if(NOT IS_SYMLINK ${root}/${folder})
    file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${folder} ${root}/${folder} SYMBOLIC)
  endif()
  set(${target}_include_root ${root} PARENT_SCOPE)
endfunction()

function(cranebench_library name)
  cmake_parse_arguments(ARG "" "FOLDER" "SOURCES;PUBLIC_LIBS;PRIVATE_LIBS;DEFINITIONS" ${ARGN})
  if(NOT ARG_FOLDER)
    file(RELATIVE_PATH ARG_FOLDER ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
  endif()
  cranebench_include_root(${name} ${ARG_FOLDER})
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC ${${name}_include_root})
  target_link_libraries(${name} PUBLIC ${ARG_PUBLIC_LIBS}
                        PRIVATE cranebench_options ${ARG_PRIVATE_LIBS})
  target_compile_definitions(${name} PUBLIC ${ARG_DEFINITIONS})
endfunction()

# The folders are the architecture (ARCHITECTURE.md), each layer linking only those below it:
#   core <- json, plant <- controllers <- sim <- scenarios <- output <- harness <- cli
add_subdirectory(core)
add_subdirectory(json)
add_subdirectory(plant)
add_subdirectory(controllers)
add_subdirectory(sim)
add_subdirectory(scenarios)
add_subdirectory(output)
add_subdirectory(harness)
add_subdirectory(cli)

# The C interface of a control law, include/cranebench/law.h, as a target: cranebench::law, an
# INTERFACE library carrying the include folder and nothing else (no room of the stack: a law
# library includes the header and nothing of cranebench). The same target is installed in the CMake
# package (packaging/: find_package(cranebench)), with the helper cranebench_add_law that builds a
# law as cranebench loads it (<name>.so, hidden visibility).
add_library(cranebench-law INTERFACE)
add_library(cranebench::law ALIAS cranebench-law)
set_target_properties(cranebench-law PROPERTIES EXPORT_NAME law)
target_include_directories(cranebench-law INTERFACE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                                                    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
include(packaging/cmake/cranebench-law.cmake)
# Example laws written against the header alone, as a user writes one (examples/laws/README.md).
add_subdirectory(examples/laws)
# The laws shipped with cranebench as law libraries, written against the same header
# (laws/CMakeLists.txt): lqr and shaped-pd, the industrial baselines.
add_subdirectory(laws)

# cmake --install, the man page (help2man), the bash completion and the Debian package (CPack);
# before tests/, whose install test needs to know whether there is a man page.
add_subdirectory(packaging)

if(CRANEBENCH_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

if(CRANEBENCH_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(CRANEBENCH_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
