# The layer order of ARCHITECTURE.md, checked from the sources (tests/layers/check_layers.py), and
# the checker against planted breaches.
add_test(NAME layer_order
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.py ${PROJECT_SOURCE_DIR})
add_test(NAME layer_order_checker_refuses_breaches
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_check_layers.py)
