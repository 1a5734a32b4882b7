# laws/: the control laws shipped with cranebench as law libraries, written against the public
# header include/cranebench/law.h alone (the industrial baselines of the fair comparison):
#   lqr.so         discrete-time LQR on the linearised x-delta and y-theta channels (lqr/)
#   shaped-pd.so   an input-shaped (ZV, ZVD, EI) trolley reference tracked by a PD loop (shaped_pd/)
# Each is built as a user's law is (cranebench_add_law: a MODULE <name>.so exporting
# cranebench_law_v1 alone), into the build tree's laws folder build/lib/cranebench/laws, where
# build/cli/cranebench finds it by name (<exe>/../lib/cranebench/laws), and installed into
# <prefix>/lib/cranebench/laws, where the installed cranebench finds it. A law's design code (the
# Riccati solver, the shaper) is a plain C++ file of its folder that tests/laws links directly.
set(CRANEBENCH_BUILD_LAW_DIR "${PROJECT_BINARY_DIR}/lib/cranebench/laws")
file(MAKE_DIRECTORY "${CRANEBENCH_BUILD_LAW_DIR}")
# cranebench loads a law only from folders that their owner alone can write (controllers/
# plugin_law.hpp): these three are made so whatever the umask; the checkout above is the user's.
foreach(dir lib lib/cranebench lib/cranebench/laws)
  file(CHMOD "${PROJECT_BINARY_DIR}/${dir}" DIRECTORY_PERMISSIONS OWNER_READ OWNER_WRITE
       OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
endforeach()

# cranebench_shipped_law(<name> <source>...): a law library of laws/, strict and installed.
function(cranebench_shipped_law name)
  cranebench_add_law(${name} ${ARGN})
  set_target_properties(${name} PROPERTIES LIBRARY_OUTPUT_DIRECTORY "${CRANEBENCH_BUILD_LAW_DIR}"
                                           C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF
                                           CXX_STANDARD 20 CXX_STANDARD_REQUIRED ON
                                           CXX_EXTENSIONS OFF)
  target_compile_options(${name} PRIVATE -Wall -Wextra -pedantic -Werror)
  install(TARGETS ${name} LIBRARY DESTINATION lib/cranebench/laws
          PERMISSIONS OWNER_READ OWNER_WRITE GROUP_READ WORLD_READ)
endfunction()

add_subdirectory(lqr)
add_subdirectory(shaped_pd)
