# The installed tree (packaging/CMakeLists.txt): `cmake --install` into a temporary prefix, then the
# installed binary from an unrelated folder (run, sweep, list, validate), its data folder, the man
# page, the Python reader and text that stands alone (test_install.sh); the bash completion against
# the options of every `cranebench <sub> --help` (test_completion.sh, also run on the installed copy).
add_test(NAME install_tree
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_install.sh ${CMAKE_COMMAND} ${PROJECT_BINARY_DIR}
                 ${PROJECT_SOURCE_DIR} $<TARGET_FILE:cranebench> $<BOOL:${CRANEBENCH_HELP2MAN}>)
add_test(NAME bash_completion
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_completion.sh
                 ${PROJECT_SOURCE_DIR}/completions/cranebench.bash $<TARGET_FILE:cranebench>)
# Each binary finds its own shipped files: the build tree's the source tree's, the installed one
# its share/cranebench.
set_tests_properties(install_tree bash_completion PROPERTIES TIMEOUT 300
                     ENVIRONMENT "CRANEBENCH_DATA_DIR=")
