# Installing cranebench (`cmake --install BUILD [--prefix DIR]`, GNUInstallDirs), its man page, its
# bash completion and its Debian package (`cpack -G DEB`, scripts/package.sh). The layout:
#   bin/cranebench
#   share/cranebench/            the shipped scenarios, gain sets, sweeps, examples (with the CSV
#                                record) and JSON Schemas, laid out as the source scenarios/ folder;
#                                the installed binary finds it from its own location
#                                (scenarios/reader/shipped_data.cpp)
#   share/cranebench/python/     the Python reader of the outputs (cranebench_results)
#   share/doc/cranebench/        README.md, ARCHITECTURE.md, LICENSE, copyright (Debian's
#                                machine-readable form of LICENSE), docs/*.md, the READMEs of
#                                scenarios/ (with links to the installed JSON Schemas) and
#                                scenarios/sweeps/, results/REPORT.md, RIG_EFFECTS.md and
#                                FAIR_COMPARISON.md with their figures: every relative link of
#                                these files resolves (tests/install/check_doc_links.py)
#   share/man/man1/cranebench.1.gz   (when help2man is found)
#   share/bash-completion/completions/cranebench
#   include/cranebench/law.h     the C interface of a control law (a law library's only header)
#   lib/cmake/cranebench/        its CMake package: find_package(cranebench), the target
#                                cranebench::law, cranebench_add_law (cmake/)
#   lib/cranebench/laws/         the installed laws folder: cranebench finds a law named <name>
#                                there as <name>.so; it holds the shipped laws (laws/: lqr.so,
#                                shaped-pd.so, installed by laws/CMakeLists.txt); the example laws
#                                are not installed there, they are examples
#   share/doc/cranebench/examples/laws/   the example laws' sources with a CMakeLists.txt of their
#                                own, built against the installed package
# The Debian package adds a postinst and a prerm (deb/): byte-compile the Python reader, remove its
# bytecode. The tests: tests/install (an install into a temporary prefix with the maintainer
# scripts run on it, the completion, the fallback Depends), scripts/package.sh (the package
# installed, tried and removed with apt-get).

# One line on what cranebench is: the man page's NAME and the package's synopsis.
set(CRANEBENCH_SUMMARY "simulate and benchmark anti-sway control of offshore container cranes")
set(CRANEBENCH_INSTALL_DATADIR "${CMAKE_INSTALL_DATADIR}/cranebench")
set(CRANEBENCH_INSTALL_DOCDIR "${CMAKE_INSTALL_DOCDIR}")

install(TARGETS cranebench RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The shipped data: every JSON and CSV file of scenarios/, not its reader (C++) nor its READMEs
# (user documentation: installed with the docs below), nor the tune files of the fair comparison
# (tune/fair: study (b) starts from results/fair/, which only the source tree has).
install(DIRECTORY ${PROJECT_SOURCE_DIR}/scenarios/ DESTINATION ${CRANEBENCH_INSTALL_DATADIR}
        FILES_MATCHING PATTERN "*.json" PATTERN "*.csv" PATTERN "reader" EXCLUDE
        PATTERN "fair" EXCLUDE)

# The Python reader: a pure-Python package next to the data it belongs to, outside Python's own
# module path (like Debian's private modules in /usr/share/<package>): no clash with a pip install of
# python/pyproject.toml, the same place whatever the prefix or the Python version. Use it with
# PYTHONPATH=<prefix>/share/cranebench/python.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/python/cranebench_results
        DESTINATION ${CRANEBENCH_INSTALL_DATADIR}/python
        PATTERN "__pycache__" EXCLUDE PATTERN "*.pyc" EXCLUDE)

# Documentation, keeping the repository's relative layout so that the links between the files work.
# The documents of the source tree alone (bench/, tools/, tests/: of what is not installed) are not
# installed, and the installed ones name them as paths, not links.
install(FILES ${PROJECT_SOURCE_DIR}/README.md ${PROJECT_SOURCE_DIR}/ARCHITECTURE.md
              ${PROJECT_SOURCE_DIR}/LICENSE
        DESTINATION ${CRANEBENCH_INSTALL_DOCDIR})

# The copyright file of Debian policy 12.5, in its machine-readable form (copyright-format 1.0),
# made from LICENSE: one Files paragraph for the whole tree (nothing is vendored), MIT.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/LICENSE)
file(READ ${PROJECT_SOURCE_DIR}/LICENSE license_text)
if(NOT license_text MATCHES "^MIT License\n\nCopyright \\(c\\) ([^\n]+)\n\n(.*[^\n])\n*$")
  message(FATAL_ERROR "LICENSE is no longer the MIT License with one Copyright line: "
                      "update the copyright file made from it in packaging/CMakeLists.txt")
endif()
set(license_holders "${CMAKE_MATCH_1}")
# The licence text as a field's continuation lines: one leading space, an empty line as " .".
string(REPLACE "\n\n" "\n.\n" license_body "${CMAKE_MATCH_2}")
string(REPLACE "\n" "\n " license_body " ${license_body}")
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/copyright @ONLY CONTENT
"Format: https://www.debian.org/doc/packaging-manuals/copyright-format/1.0/
Upstream-Name: cranebench

Files: *
Copyright: @license_holders@
License: MIT

License: MIT
@license_body@
")
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/copyright DESTINATION ${CRANEBENCH_INSTALL_DOCDIR})
file(GLOB docs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/docs/*.md)
install(FILES ${docs} DESTINATION ${CRANEBENCH_INSTALL_DOCDIR}/docs)
# The shipped laws' documents (laws/lqr.so and laws/shaped-pd.so themselves: laws/CMakeLists.txt).
install(FILES ${PROJECT_SOURCE_DIR}/laws/lqr/README.md DESTINATION ${CRANEBENCH_INSTALL_DOCDIR}/laws/lqr)
install(FILES ${PROJECT_SOURCE_DIR}/laws/shaped_pd/README.md
        DESTINATION ${CRANEBENCH_INSTALL_DOCDIR}/laws/shaped_pd)
install(FILES ${PROJECT_SOURCE_DIR}/scenarios/README.md
        DESTINATION ${CRANEBENCH_INSTALL_DOCDIR}/scenarios)
# scenarios/README.md links the JSON Schemas beside it; installed, they are data (share/cranebench)
# and the README is documentation: relative symbolic links beside the installed README, to the
# installed schemas, keep its links working (absolute ones when a folder is given absolute).
file(GLOB schemas RELATIVE ${PROJECT_SOURCE_DIR}/scenarios CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/scenarios/*.schema.json)
if(IS_ABSOLUTE "${CRANEBENCH_INSTALL_DATADIR}" OR IS_ABSOLUTE "${CRANEBENCH_INSTALL_DOCDIR}")
  cmake_path(ABSOLUTE_PATH CRANEBENCH_INSTALL_DATADIR BASE_DIRECTORY "${CMAKE_INSTALL_PREFIX}"
             OUTPUT_VARIABLE schemas_from_doc)
else()
  file(RELATIVE_PATH schemas_from_doc "/${CRANEBENCH_INSTALL_DOCDIR}/scenarios"
       "/${CRANEBENCH_INSTALL_DATADIR}")
endif()
set(schema_links)
foreach(schema IN LISTS schemas)
  set(link ${CMAKE_CURRENT_BINARY_DIR}/doc-links/${schema})
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/doc-links)
  file(CREATE_LINK ${schemas_from_doc}/${schema} ${link} SYMBOLIC)
  list(APPEND schema_links ${link})
endforeach()
install(FILES ${schema_links} DESTINATION ${CRANEBENCH_INSTALL_DOCDIR}/scenarios)
install(FILES ${PROJECT_SOURCE_DIR}/scenarios/sweeps/README.md
        DESTINATION ${CRANEBENCH_INSTALL_DOCDIR}/scenarios/sweeps)
install(FILES ${PROJECT_SOURCE_DIR}/results/REPORT.md ${PROJECT_SOURCE_DIR}/results/RIG_EFFECTS.md
              ${PROJECT_SOURCE_DIR}/results/FAIR_COMPARISON.md
        DESTINATION ${CRANEBENCH_INSTALL_DOCDIR}/results)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/results/figures DESTINATION ${CRANEBENCH_INSTALL_DOCDIR}/results
        FILES_MATCHING PATTERN "*.png")

# The law interface: the header, the CMake package (an INTERFACE target carrying the include folder,
# exported so that its include folder is relative to the installed prefix; the helper
# cranebench_add_law; a version file, arch-independent: the package holds no binary), the laws
# folder, and the example laws as documentation. The laws folder is not GNUInstallDirs' LIBDIR
# (lib/<multiarch> with a /usr prefix on Debian): cranebench finds it from its own bin/ as
# ../lib/cranebench/laws. Folders 0755: cranebench refuses a law that anyone but its owner (and
# root) can write, or whose folder they can.
set(CRANEBENCH_INSTALL_LAWDIR "lib/cranebench/laws")
set(CRANEBENCH_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/cranebench")
install(FILES ${PROJECT_SOURCE_DIR}/include/cranebench/law.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/cranebench)
install(TARGETS cranebench-law EXPORT cranebench-targets)
install(EXPORT cranebench-targets NAMESPACE cranebench:: FILE cranebench-targets.cmake
        DESTINATION ${CRANEBENCH_INSTALL_CMAKEDIR})
include(CMakePackageConfigHelpers)
# The ABI version as the header defines it, for CRANEBENCH_LAW_ABI_VERSION in the package.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             ${PROJECT_SOURCE_DIR}/include/cranebench/law.h)
file(STRINGS ${PROJECT_SOURCE_DIR}/include/cranebench/law.h abi_line
     REGEX "^#define CRANEBENCH_LAW_ABI_VERSION [0-9]+u$")
if(NOT abi_line MATCHES "^#define CRANEBENCH_LAW_ABI_VERSION ([0-9]+)u$")
  message(FATAL_ERROR "include/cranebench/law.h: no '#define CRANEBENCH_LAW_ABI_VERSION <n>u' line")
endif()
set(CRANEBENCH_LAW_ABI_VERSION ${CMAKE_MATCH_1})
configure_package_config_file(cmake/cranebench-config.cmake.in
                              ${CMAKE_CURRENT_BINARY_DIR}/cranebench-config.cmake
                              INSTALL_DESTINATION ${CRANEBENCH_INSTALL_CMAKEDIR}
                              PATH_VARS CMAKE_INSTALL_INCLUDEDIR CMAKE_INSTALL_BINDIR
                                        CRANEBENCH_INSTALL_LAWDIR)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/cranebench-config-version.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion
                                 ARCH_INDEPENDENT)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/cranebench-config.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/cranebench-config-version.cmake
              ${CMAKE_CURRENT_SOURCE_DIR}/cmake/cranebench-law.cmake
        DESTINATION ${CRANEBENCH_INSTALL_CMAKEDIR})
install(DIRECTORY DESTINATION ${CRANEBENCH_INSTALL_LAWDIR}
        DIRECTORY_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE
                              WORLD_READ WORLD_EXECUTE)
install(FILES ${PROJECT_SOURCE_DIR}/examples/laws/ngo_hong_smc.c
              ${PROJECT_SOURCE_DIR}/examples/laws/pd_swing.cpp
              ${PROJECT_SOURCE_DIR}/examples/laws/broken.c
              ${PROJECT_SOURCE_DIR}/examples/laws/bench_law.cpp
              ${PROJECT_SOURCE_DIR}/examples/laws/CMakeLists.txt
              ${PROJECT_SOURCE_DIR}/examples/laws/README.md
        DESTINATION ${CRANEBENCH_INSTALL_DOCDIR}/examples/laws)
set(CRANEBENCH_INSTALL_LAWDIR "${CRANEBENCH_INSTALL_LAWDIR}" PARENT_SCOPE)

# The man page, generated from the binary's own --help and --version by help2man, with the sections
# of cranebench.h2m and one subsection per subcommand (its --help: man_include.sh).
find_program(CRANEBENCH_HELP2MAN help2man DOC "help2man, for the man page cranebench.1")
if(CRANEBENCH_HELP2MAN)
  set(man_include ${CMAKE_CURRENT_BINARY_DIR}/cranebench.h2m)
  set(man_page ${CMAKE_CURRENT_BINARY_DIR}/cranebench.1)
  add_custom_command(
    OUTPUT ${man_page}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/man_include.sh $<TARGET_FILE:cranebench>
            ${CMAKE_CURRENT_SOURCE_DIR}/cranebench.h2m ${man_include}
    COMMAND ${CMAKE_COMMAND} -E env CRANEBENCH_DATA_DIR= ${CRANEBENCH_HELP2MAN} --no-info
            --section=1 --name=${CRANEBENCH_SUMMARY} --include=${man_include}
            --output=${man_page} $<TARGET_FILE:cranebench>
    DEPENDS cranebench ${CMAKE_CURRENT_SOURCE_DIR}/man_include.sh
            ${CMAKE_CURRENT_SOURCE_DIR}/cranebench.h2m
    COMMENT "Generating the man page cranebench.1 (help2man)"
    VERBATIM)
  # Debian policy compresses man pages; man reads both.
  add_custom_command(
    OUTPUT ${man_page}.gz
    COMMAND gzip -9 -n -f -k ${man_page}
    DEPENDS ${man_page}
    VERBATIM)
  add_custom_target(cranebench_man ALL DEPENDS ${man_page}.gz)
  install(FILES ${man_page}.gz DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
else()
  message(STATUS "help2man not found: no man page (Debian: apt-get install help2man)")
endif()

# The bash completion, where bash-completion loads it on demand: its completionsdir, taken relative
# to bash-completion's prefix so that it lands under this install's prefix
# (share/bash-completion/completions, which bash-completion also searches under every
# $XDG_DATA_DIRS, /usr/local/share included).
set(completions_dir "${CMAKE_INSTALL_DATADIR}/bash-completion/completions")
find_package(PkgConfig QUIET)
if(PKG_CONFIG_FOUND)
  pkg_get_variable(bash_completion_dir bash-completion completionsdir)
  pkg_get_variable(bash_completion_prefix bash-completion prefix)
  if(bash_completion_dir AND bash_completion_prefix
     AND bash_completion_dir MATCHES "^${bash_completion_prefix}/(.+)$")
    set(completions_dir "${CMAKE_MATCH_1}")
  endif()
endif()
set(CRANEBENCH_INSTALL_BASH_COMPLETIONDIR "${completions_dir}" CACHE STRING
    "Where the bash completion is installed (relative to the prefix, or absolute)")
install(FILES ${PROJECT_SOURCE_DIR}/completions/cranebench.bash
        DESTINATION ${CRANEBENCH_INSTALL_BASH_COMPLETIONDIR} RENAME cranebench)

# The Debian package: cpack -G DEB in the build folder (scripts/package.sh).
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME cranebench)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_VENDOR "The cranebench authors")
set(CRANEBENCH_MAINTAINER "cranebench maintainers <maintainers@users.noreply.cranebench.example>"
    CACHE STRING "Maintainer of the Debian package")
set(CPACK_PACKAGE_CONTACT "${CRANEBENCH_MAINTAINER}")
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "${CRANEBENCH_MAINTAINER}")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${CRANEBENCH_SUMMARY}")
# At most 80 columns a line (Debian policy 5.6.13); CPACK_VERBATIM_VARIABLES keeps its quotes intact
# in CPackConfig.cmake.
set(CPACK_VERBATIM_VARIABLES ON)
set(CPACK_PACKAGE_DESCRIPTION
    "cranebench simulates a container crane on a rolling, pitching and heaving
ship (trolley in x and y, payload swinging in two angles, uncertain payload
mass and rope length, impacts) in a sampled-data loop with a 1 kHz
controller, and runs on it the adaptive sliding-mode controller of the paper
\"Adaptive Sliding-Mode Control of an Offshore Container Crane With Unknown
Disturbances\", the Ngo-Hong SMC and the Zhu-Khayati ASMC: batches of runs
and parameter sweeps in parallel, HDF5 traces, swing-reduction metrics (JSON,
CSV), a regression gate and an analysis of the sliding dynamics. It ships the
paper's scenarios and gain sets, the JSON Schemas of its input files and a
Python reader of its outputs (/usr/share/cranebench/python). Any control law can be
added as a shared library written against the C header cranebench/law.h,
installed with its CMake package (find_package(cranebench)) and example laws
(/usr/share/doc/cranebench/examples/laws).")
set(CPACK_RESOURCE_FILE_LICENSE ${PROJECT_SOURCE_DIR}/LICENSE)
set(CPACK_STRIP_FILES ON)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # cranebench_<version>_<arch>.deb
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
# The runtime dependencies: dpkg-shlibdeps (dpkg-dev) reads the libraries the binary links (SUNDIALS,
# HDF5, libdeflate, NLopt, libstdc++, libgcc, libc) and names their packages with minimal versions.
# Without it, the packages that provide them on Debian 12: the ctest package_fallback_depends
# (tests/install/test_fallback_depends.sh) checks this list against the binary's NEEDED libraries
# and `dpkg -S`.
set(CRANEBENCH_FALLBACK_DEPENDS
    "libc6, libgcc-s1, libstdc++6, libhdf5-103-1, libdeflate0, libsundials-cvode6, libsundials-arkode5, libnlopt0")
set(CRANEBENCH_FALLBACK_DEPENDS "${CRANEBENCH_FALLBACK_DEPENDS}" PARENT_SCOPE)
find_program(CRANEBENCH_DPKG_SHLIBDEPS dpkg-shlibdeps)
if(CRANEBENCH_DPKG_SHLIBDEPS)
  set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
else()
  set(CPACK_DEBIAN_PACKAGE_DEPENDS "${CRANEBENCH_FALLBACK_DEPENDS}")
endif()
# The maintainer scripts (deb/): postinst byte-compiles the Python reader, prerm removes its bytecode,
# so that `apt-get remove` leaves nothing (Debian's own Python modules are handled alike).
cmake_path(ABSOLUTE_PATH CRANEBENCH_INSTALL_DATADIR BASE_DIRECTORY "${CPACK_PACKAGING_INSTALL_PREFIX}"
           OUTPUT_VARIABLE CRANEBENCH_PACKAGE_PYTHONDIR)
string(APPEND CRANEBENCH_PACKAGE_PYTHONDIR /python)
foreach(script postinst prerm)
  configure_file(deb/${script}.in deb/${script} @ONLY
                 FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE
                                  WORLD_READ WORLD_EXECUTE)
  list(APPEND CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA ${CMAKE_CURRENT_BINARY_DIR}/deb/${script})
endforeach()
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "bash-completion")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "python3, python3-numpy, python3-h5py, python3-pandas")
include(CPack)
