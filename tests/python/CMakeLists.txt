# Unit tests of the Python reader (python/cranebench_results) on outputs the real binary writes.
# Debian's /usr/bin/python3 (python3-numpy, python3-h5py; the pandas tests skip without
# python3-pandas). No bytecode is written into the source tree.
add_test(NAME python_reader
         COMMAND /usr/bin/python3 -m unittest discover -v -s ${PROJECT_SOURCE_DIR}/python/tests
                 -p "test_*.py")
set_tests_properties(python_reader PROPERTIES
  ENVIRONMENT "CRANEBENCH_BINARY=$<TARGET_FILE:cranebench>;CRANEBENCH_TEST_LAW=$<TARGET_FILE:pd-swing>;PYTHONPATH=${PROJECT_SOURCE_DIR}/python;PYTHONDONTWRITEBYTECODE=1"
  TIMEOUT 600
  LABELS python)
