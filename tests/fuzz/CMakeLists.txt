# libFuzzer targets over every reader of user files (README.md). Configured by -DCRANEBENCH_FUZZ=ON
# with clang (CC=clang CXX=clang++); scripts/fuzz.sh builds and runs them.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "CRANEBENCH_FUZZ needs clang and libFuzzer (configure with CC=clang "
                      "CXX=clang++; Debian packages clang-14 libclang-rt-14-dev)")
endif()

# Every library the targets link is compiled with coverage instrumentation and ASan + UBSan (all
# of them go through cranebench_options); UB aborts instead of recovering, so it is a finding.
target_compile_options(cranebench_options INTERFACE -fsanitize=fuzzer-no-link,address,undefined
                                                    -fno-sanitize-recover=all -fno-omit-frame-pointer)
target_link_options(cranebench_options INTERFACE -fsanitize=address,undefined)

add_library(cranebench_fuzz_support STATIC fuzz_support.cpp)
target_link_libraries(cranebench_fuzz_support PUBLIC cranebench_batch PRIVATE cranebench_options)
cranebench_include_root(cranebench_fuzz_support tests/fuzz)
target_include_directories(cranebench_fuzz_support PUBLIC ${cranebench_fuzz_support_include_root})

foreach(target scenario gain_set sweep ship_table set_override)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE cranebench_fuzz_support cranebench_options)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
