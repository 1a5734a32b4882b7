# Installing cranebench (`cmake --install BUILD [--prefix DIR]`, GNUInstallDirs), its man page, its
# bash completion and its Debian package (`cpack -G DEB`, scripts/package.sh). The layout:
#   bin/cranebench
#   share/cranebench/            the shipped scenarios, gain sets, sweeps, examples (with the CSV
#                                record) and JSON Schemas, laid out as the source scenarios/ folder;
#                                the installed binary finds it from its own location
#                                (scenarios/reader/shipped_data.cpp)
#   share/cranebench/python/     the Python reader of the outputs (cranebench_results)
#   share/doc/cranebench/        README.md, ARCHITECTURE.md, LICENSE, docs/design.md, the READMEs of
#                                scenarios/ and scenarios/sweeps/, results/REPORT.md,
#                                RIG_EFFECTS.md and FAIR_COMPARISON.md with their figures: the README's relative links hold
#   share/man/man1/cranebench.1.gz   (when help2man is found)
#   share/bash-completion/completions/cranebench
# The tests: tests/install (an install into a temporary prefix, the completion).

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
install(FILES ${PROJECT_SOURCE_DIR}/README.md ${PROJECT_SOURCE_DIR}/ARCHITECTURE.md
              ${PROJECT_SOURCE_DIR}/LICENSE
        DESTINATION ${CRANEBENCH_INSTALL_DOCDIR})
install(FILES ${PROJECT_SOURCE_DIR}/docs/design.md DESTINATION ${CRANEBENCH_INSTALL_DOCDIR}/docs)
install(FILES ${PROJECT_SOURCE_DIR}/scenarios/README.md
        DESTINATION ${CRANEBENCH_INSTALL_DOCDIR}/scenarios)
install(FILES ${PROJECT_SOURCE_DIR}/scenarios/sweeps/README.md
        DESTINATION ${CRANEBENCH_INSTALL_DOCDIR}/scenarios/sweeps)
install(FILES ${PROJECT_SOURCE_DIR}/results/REPORT.md ${PROJECT_SOURCE_DIR}/results/RIG_EFFECTS.md
              ${PROJECT_SOURCE_DIR}/results/FAIR_COMPARISON.md
        DESTINATION ${CRANEBENCH_INSTALL_DOCDIR}/results)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/results/figures DESTINATION ${CRANEBENCH_INSTALL_DOCDIR}/results
        FILES_MATCHING PATTERN "*.png")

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
Python reader of its outputs (/usr/share/cranebench/python).")
set(CPACK_RESOURCE_FILE_LICENSE ${PROJECT_SOURCE_DIR}/LICENSE)
set(CPACK_STRIP_FILES ON)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # cranebench_<version>_<arch>.deb
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
# The runtime dependencies: dpkg-shlibdeps (dpkg-dev) reads the libraries the binary links (SUNDIALS,
# HDF5, libdeflate, NLopt, libstdc++, libgcc, libc) and names their packages with minimal versions. Without it,
# the packages that provide them on Debian 12 (`ldd build/cli/cranebench` + `dpkg -S`).
find_program(CRANEBENCH_DPKG_SHLIBDEPS dpkg-shlibdeps)
if(CRANEBENCH_DPKG_SHLIBDEPS)
  set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
else()
  set(CPACK_DEBIAN_PACKAGE_DEPENDS
      "libc6, libgcc-s1, libstdc++6, libhdf5-103-1, libdeflate0, libsundials-cvode6, libsundials-arkode5, libnlopt-cxx0")
endif()
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "bash-completion")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "python3, python3-numpy, python3-h5py, python3-pandas")
include(CPack)
