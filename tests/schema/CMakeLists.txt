# The JSON Schemas of scenarios and gain sets (scenarios/*.schema.json) against the loader, with
# Debian's python3-jsonschema (Draft 2020-12): shipped files (as written and as resolved by the
# binary), the corpus in corpus/, cases generated from the schemas and the key tables of
# scenarios/README.md (check_schemas.py explains each).
add_test(NAME schema_agrees_with_loader
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_schemas.py
                 --binary $<TARGET_FILE:cranebench> --source-dir ${PROJECT_SOURCE_DIR})
# Bare names ("c1-waves", "paper") are the shipped files of this tree.
set_tests_properties(schema_agrees_with_loader PROPERTIES TIMEOUT 300
                     ENVIRONMENT "CRANEBENCH_DATA_DIR=")
# The generated files (gain-set.schema.json, scenario.schema.json, the tune schema's copy of the
# integrator section under $defs/integrator, the gain-set key table of scenarios/README.md) are what
# `cranebench schema` prints: a field-table change without scripts/update_generated.sh fails here,
# with the diff.
add_test(NAME schema_generated_files_current
         COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/update_generated.sh --check
                 $<TARGET_FILE:cranebench>
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
