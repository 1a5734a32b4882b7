# What the benchmarks and the integrator study share: harsh.json and the gain sets loaded through
# scenarios/reader, and the integrator candidates as JSON (harsh_setup.hpp).
add_library(cranebench_bench_support STATIC harsh_setup.cpp)
target_link_libraries(cranebench_bench_support PUBLIC cranebench_scenarios PRIVATE cranebench_options)
cranebench_include_root(cranebench_bench_support bench)
target_include_directories(cranebench_bench_support PUBLIC ${cranebench_bench_support_include_root})

# Google Benchmark kernels (control-law steps, plant RHS, model matrices, whole runs, the cost of
# the law interface), with the counting operator new they share (operator_new_count.hpp).
# bench_law_interface.cpp loads the law libraries named by CRANEBENCH_BENCH_LAW at run time; by
# default the C twin of the Ngo–Hong SMC built in examples/laws, whose path it is given here.
file(GLOB BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
if(BENCH_SOURCES)
  add_executable(cranebench_bench ${BENCH_SOURCES} operator_new_count.cpp)
  target_link_libraries(cranebench_bench PRIVATE cranebench_bench_support cranebench::law
                        benchmark::benchmark benchmark::benchmark_main cranebench_options)
  target_compile_definitions(cranebench_bench PRIVATE
    CRANEBENCH_BENCH_DEFAULT_LAW="$<TARGET_FILE:ngo-hong-smc-c>")
  add_dependencies(cranebench_bench ngo-hong-smc-c)
endif()

# Accuracy/cost study of the integrator choices (docs/performance.md, bench/README.md).
add_executable(cranebench_integrator_study integrator_study.cpp)
target_link_libraries(cranebench_integrator_study PRIVATE cranebench_bench_support cranebench_output CLI11::CLI11
                      cranebench_options)

# Size and CPU of the candidate trace encodings on a real traces.h5 (docs/performance.md, "Output
# cost and parallel scaling"; bench/README.md).
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBDEFLATE REQUIRED IMPORTED_TARGET libdeflate)
add_executable(cranebench_trace_encoding_study trace_encoding_study.cpp)
target_link_libraries(cranebench_trace_encoding_study PRIVATE cranebench_output CLI11::CLI11
                      PkgConfig::LIBDEFLATE HDF5::HDF5 cranebench_options)
