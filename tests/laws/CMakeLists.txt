# The example laws (examples/laws) as cranebench sees them, through include/cranebench/law.h:
# test_laws opens the built libraries with dlopen (their paths as compile definitions) and checks
# their descriptions, the C twin of the Ngo–Hong SMC bit for bit against the built-in law (it links
# cranebench_controllers for that), pd-swing's rules and its damping in a closed loop on the crane
# model, broken's failure modes. The header alone as C99 and C++20, and the libraries' exports.
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(test_laws ${sources})
target_link_libraries(test_laws PRIVATE cranebench_controllers cranebench::law GTest::gtest
                      GTest::gtest_main cranebench_options ${CMAKE_DL_LIBS})
target_compile_definitions(test_laws PRIVATE
  CRANEBENCH_LAW_NGO_HONG_SMC_C="$<TARGET_FILE:ngo-hong-smc-c>"
  CRANEBENCH_LAW_PD_SWING="$<TARGET_FILE:pd-swing>"
  CRANEBENCH_LAW_BROKEN="$<TARGET_FILE:broken>")
add_dependencies(test_laws ngo-hong-smc-c pd-swing broken)
gtest_discover_tests(test_laws DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# The header compiles alone, first and only include, with every warning an error: as C99 and as
# C++20, as a law's author compiles it.
set(header_flags -Wall -Wextra -pedantic -Werror -fsyntax-only -I${PROJECT_SOURCE_DIR}/include)
add_test(NAME law_header_c99
         COMMAND ${CMAKE_C_COMPILER} -std=c99 ${header_flags} -Wstrict-prototypes
                 -Wmissing-prototypes -x c ${CMAKE_CURRENT_SOURCE_DIR}/header_alone.c)
add_test(NAME law_header_cxx20
         COMMAND ${CMAKE_CXX_COMPILER} -std=c++20 ${header_flags} -x c++
                 ${CMAKE_CURRENT_SOURCE_DIR}/header_alone.c)
add_test(NAME law_exports
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_exports.sh $<TARGET_FILE:ngo-hong-smc-c>
                 $<TARGET_FILE:pd-swing> $<TARGET_FILE:broken>)

# Law libraries the loader refuses (bad_law.c, one per BAD_LAW_* macro) and one it accepts, for the
# host's tests of loading (tests/harness/test_plugin_laws.cpp, which also runs the example laws).
set(bad_law_variants ok abi size builtin_name upper_name default twice no_entry)
foreach(variant ${bad_law_variants})
  string(REPLACE "_" "-" name "bad-law-${variant}")
  string(TOUPPER "BAD_LAW_${variant}" macro)
  add_library(${name} MODULE bad_law.c)
  set_target_properties(${name} PROPERTIES PREFIX "" C_STANDARD 99 C_VISIBILITY_PRESET hidden)
  target_compile_definitions(${name} PRIVATE ${macro})
  target_link_libraries(${name} PRIVATE cranebench::law)
  list(APPEND bad_law_files "$<TARGET_FILE:${name}>")
  add_dependencies(test_harness ${name})
endforeach()
target_compile_definitions(test_harness PRIVATE
  CRANEBENCH_BAD_LAW_DIR="$<TARGET_FILE_DIR:bad-law-ok>"
  CRANEBENCH_LAW_NGO_HONG_SMC_C="$<TARGET_FILE:ngo-hong-smc-c>"
  CRANEBENCH_LAW_PD_SWING="$<TARGET_FILE:pd-swing>"
  CRANEBENCH_LAW_BROKEN="$<TARGET_FILE:broken>")
add_dependencies(test_harness ngo-hong-smc-c pd-swing broken)

# ---- lqr (laws/lqr): its design checked against its equations and SciPy ----
# test_laws (test_lqr_design.cpp, test_lqr.cpp) links the design and the crane model (the finite
# differences of the linearisation) and opens lqr.so; lqr/lqr_design_dump prints the designs of
# lqr_cases.hpp for lqr_vs_scipy.py (Debian's /usr/bin/python3 with numpy, scipy and mpmath).
target_link_libraries(test_laws PRIVATE lqr-design cranebench_plant)
target_compile_definitions(test_laws PRIVATE CRANEBENCH_LAW_LQR="$<TARGET_FILE:lqr>")
add_dependencies(test_laws lqr)
add_executable(lqr_design_dump lqr/lqr_design_dump.cpp)
target_link_libraries(lqr_design_dump PRIVATE lqr-design cranebench_options)
add_test(NAME lqr_vs_scipy
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/lqr_vs_scipy.py
                 $<TARGET_FILE:lqr_design_dump>)
# init and step allocate nothing (malloc interposed and counted around them).
add_executable(lqr_no_heap lqr/lqr_no_heap.cpp)
target_link_libraries(lqr_no_heap PRIVATE cranebench::law ${CMAKE_DL_LIBS})
add_dependencies(lqr_no_heap lqr)
add_test(NAME lqr_no_heap COMMAND lqr_no_heap $<TARGET_FILE:lqr>)
add_test(NAME lqr_exports
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_exports.sh $<TARGET_FILE:lqr>)
# (end of lqr)

# ---- shaped-pd (laws/shaped_pd): its shapers checked against the textbook formulas ----
# test_shaper.cpp links the design library (shaper.hpp); test_shaped_pd.cpp opens shaped-pd.so.
target_link_libraries(test_laws PRIVATE shaped-pd-design)
target_compile_definitions(test_laws PRIVATE
  CRANEBENCH_LAW_SHAPED_PD="$<TARGET_FILE:shaped-pd>")
add_dependencies(test_laws shaped-pd)
add_test(NAME law_exports_shaped_pd
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_exports.sh $<TARGET_FILE:shaped-pd>)
# (end of shaped-pd)

# The harness's tests find the shipped laws by name in the build tree's laws folder
# (tests/harness/test_shipped_laws.cpp), as build/cli/cranebench does.
add_dependencies(test_harness lqr shaped-pd)
