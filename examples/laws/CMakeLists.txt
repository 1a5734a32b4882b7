# The example laws, each built as cranebench loads a law: a MODULE <name>.so (cranebench_add_law)
# against cranebench/law.h alone.
#   ngo-hong-smc-c.so   the built-in Ngo–Hong SMC written again in C99, bit for bit the same
#   pd-swing.so         PID trolley control with swing-rate feedback, in C++
#   broken.so           fails on purpose (gain `mode`), for the isolation tests
#   bench-law           the cost of one step of any law library (Google Benchmark, when found)
# In the cranebench tree this folder is added from the top-level CMakeLists.txt (cranebench::law and
# cranebench_add_law are defined there). Installed (share/doc/cranebench/examples/laws) it stands
# alone, built against the installed CMake package:
#   cmake -S <prefix>/share/doc/cranebench/examples/laws -B build -DCMAKE_PREFIX_PATH=<prefix>
#   cmake --build build
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  cmake_minimum_required(VERSION 3.16)
  project(cranebench_example_laws LANGUAGES C CXX)
  find_package(cranebench REQUIRED)
  if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
  endif()
endif()

cranebench_add_law(ngo-hong-smc-c ngo_hong_smc.c)
cranebench_add_law(pd-swing pd_swing.cpp)
cranebench_add_law(broken broken.c)

# Strict, as a law shared with others should compile: plain C99 or C++20 (designated initializers), every warning an error.
foreach(law ngo-hong-smc-c pd-swing broken)
  set_target_properties(${law} PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF
                                          CXX_STANDARD 20 CXX_STANDARD_REQUIRED ON
                                          CXX_EXTENSIONS OFF)
  target_compile_options(${law} PRIVATE -Wall -Wextra -pedantic -Werror)
endforeach()
# The twin reproduces the built-in law bit for bit, so it rounds every product and every sum apart
# as cranebench's own code does: cranebench sets no -ffp-contract and no -march, and g++ on x86-64
# without -march has no fused multiply-add to contract to (its objects hold no vfmadd). Contracted,
# as with -mfma and g++'s default -ffp-contract=fast, the twin differs from the built-in law by
# 1 ulp or more in 40 % (random samples) to 75 % (the closed loop) of the values compared by
# tests/laws/test_ngo_hong_smc_c.cpp.
target_compile_options(ngo-hong-smc-c PRIVATE -ffp-contract=off)

# bench-law LAW.so: a law's step timed through the header (Google Benchmark; in the cranebench tree
# only with the benchmarks on).
if(NOT DEFINED CRANEBENCH_BUILD_BENCH OR CRANEBENCH_BUILD_BENCH)
  find_package(benchmark QUIET)
endif()
if(benchmark_FOUND)
  add_executable(bench-law bench_law.cpp)
  target_link_libraries(bench-law PRIVATE cranebench::law benchmark::benchmark ${CMAKE_DL_LIBS})
  set_target_properties(bench-law PROPERTIES CXX_STANDARD 20 CXX_STANDARD_REQUIRED ON
                                             CXX_EXTENSIONS OFF)
  target_compile_options(bench-law PRIVATE -Wall -Wextra -pedantic -Werror)
endif()
