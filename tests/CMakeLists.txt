include(GoogleTest)

# One GoogleTest binary per layer; each links only the layer it tests (and what that pulls in).
function(cranebench_layer_tests layer library)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/*.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(test_${layer} ${sources})
  target_link_libraries(test_${layer} PRIVATE ${library} GTest::gtest GTest::gtest_main
                        cranebench_options)
  target_include_directories(test_${layer} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(test_${layer} PRIVATE CRANEBENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(layer STREQUAL "cli" AND TARGET cranebench)
    # End-to-end tests drive the real binary.
    target_compile_definitions(test_${layer} PRIVATE CRANEBENCH_BINARY="$<TARGET_FILE:cranebench>")
    add_dependencies(test_${layer} cranebench)
  endif()
  gtest_discover_tests(test_${layer} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

cranebench_layer_tests(core cranebench_core)
cranebench_layer_tests(plant cranebench_plant)
# The laws are also checked in the closed loop (test_sliding_mode.cpp), hence the simulator.
cranebench_layer_tests(controllers "cranebench_controllers;cranebench_sim")
cranebench_layer_tests(sim cranebench_sim)
cranebench_layer_tests(scenarios cranebench_scenarios)
cranebench_layer_tests(json cranebench_json)
cranebench_layer_tests(output cranebench_output)
cranebench_layer_tests(harness "cranebench_batch;cranebench_tune")
cranebench_layer_tests(cli "cranebench_tune;cranebench_check")
# These read trace files back with HDF5's C API (cranebench_output keeps HDF5 PRIVATE).
foreach(reader test_output test_harness test_cli)
  if(TARGET ${reader})
    target_link_libraries(${reader} PRIVATE HDF5::HDF5)
  endif()
endforeach()

# The example laws through the law interface (tests/laws).
add_subdirectory(laws)

# The layer order (tests/layers).
add_subdirectory(layers)

# Script tests (figure tool).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tools/CMakeLists.txt AND TARGET cranebench)
  add_subdirectory(tools)
endif()

# Python reader tests (python/cranebench_results).
if(TARGET cranebench)
  add_subdirectory(python)
endif()

# The JSON Schemas against the loader (python3-jsonschema; tests/schema/check_schemas.py).
if(TARGET cranebench)
  add_subdirectory(schema)
endif()

# The installed tree and the bash completion (packaging/; tests/install).
if(TARGET cranebench)
  add_subdirectory(install)
endif()
