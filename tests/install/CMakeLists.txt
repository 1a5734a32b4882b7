# The installed tree (packaging/CMakeLists.txt): `cmake --install` into a temporary prefix, then the
# installed binary from an unrelated folder (run, sweep, list, validate), its data folder, the man
# page, the Python reader, the Debian package's postinst and prerm, the links of the installed
# documents (check_doc_links.py) and text that stands alone (test_install.sh); the bash completion
# against the options of every `cranebench <sub> --help` (test_completion.sh, also run on the
# installed copy).
add_test(NAME install_tree
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_install.sh ${CMAKE_COMMAND} ${PROJECT_BINARY_DIR}
                 ${PROJECT_SOURCE_DIR} $<TARGET_FILE:cranebench> $<BOOL:${CRANEBENCH_HELP2MAN}>)
# The law interface installed: the header, the CMake package and the examples, built out of tree
# against the installed prefix (test_law_package.sh), then run by the installed binary (skipped
# until the host loads laws).
add_test(NAME install_law_package
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_law_package.sh ${CMAKE_COMMAND}
                 ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${CMAKE_C_COMPILER}
                 ${CMAKE_CXX_COMPILER})
set_tests_properties(install_law_package PROPERTIES TIMEOUT 300 ENVIRONMENT "CRANEBENCH_DATA_DIR=")
# The package's fallback Depends against the libraries the binary links. Not under the sanitizers:
# their runtime libraries are linked too, and the package is built without them.
add_test(NAME package_fallback_depends
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_fallback_depends.sh $<TARGET_FILE:cranebench>
                 "${CRANEBENCH_FALLBACK_DEPENDS}")
if(CRANEBENCH_SANITIZE OR CRANEBENCH_TSAN)
  set_tests_properties(package_fallback_depends PROPERTIES DISABLED ON)
endif()
add_test(NAME bash_completion
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_completion.sh
                 ${PROJECT_SOURCE_DIR}/completions/cranebench.bash $<TARGET_FILE:cranebench>)
# Each binary finds its own shipped files: the build tree's the source tree's, the installed one
# its share/cranebench.
set_tests_properties(install_tree bash_completion PROPERTIES TIMEOUT 300
                     ENVIRONMENT "CRANEBENCH_DATA_DIR=")
