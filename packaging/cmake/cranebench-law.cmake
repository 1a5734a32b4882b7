# cranebench_add_law(<name> <source>...): a cranebench control law, built as the host loads it.
#
# A MODULE library (dlopen-ed, never linked) named exactly <name>.so, no `lib` prefix: cranebench
# finds a law given by name as <folder>/<name>.so in its laws folders, so the file name is the law's
# name (the `name` of its cranebench_law, [a-z0-9-], 1-64 characters). Compiled against
# cranebench::law (the header cranebench/law.h alone) with hidden visibility: the one symbol it
# exports is the entry cranebench_law_v1, which the header marks CRANEBENCH_LAW_EXPORT. Linked with
# no undefined symbols (the host exports none to its laws), and with the C maths library.
#
# Part of the CMake package (find_package(cranebench): cranebench-config.cmake) and of the build
# tree (examples/laws). docs/writing-a-law.md shows it in use.
function(cranebench_add_law name)
  if(NOT name MATCHES "^[a-z0-9-]+$")
    message(FATAL_ERROR "cranebench_add_law: '${name}' is not a law name ([a-z0-9-], 1-64 "
                        "characters): the file name <name>.so must be the law's name")
  endif()
  string(LENGTH "${name}" length)
  if(length GREATER 64)
    message(FATAL_ERROR "cranebench_add_law: '${name}' is longer than 64 characters")
  endif()
  if(NOT ARGN)
    message(FATAL_ERROR "cranebench_add_law(${name}): no source files")
  endif()
  add_library(${name} MODULE ${ARGN})
  target_link_libraries(${name} PRIVATE cranebench::law)
  set_target_properties(${name} PROPERTIES
    PREFIX ""
    OUTPUT_NAME "${name}"
    SUFFIX ".so"
    C_VISIBILITY_PRESET hidden
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON)
  if(CMAKE_SYSTEM_NAME STREQUAL "Linux")
    target_link_options(${name} PRIVATE "LINKER:--no-undefined")
    target_link_libraries(${name} PRIVATE m)
  endif()
endfunction()
