# The source tree's layers: each folder of libphotonmap/src includes only from
# the folders below it (the order is LAYERS in check_layers.py, tabled in
# README.md). The second test runs the check on a fixture that reaches up, so
# a check that stopped seeing includes would fail too.
set(_pm_layers_python /usr/bin/python3)
if(NOT EXISTS ${_pm_layers_python})
  set(_pm_layers_python ${Python3_EXECUTABLE})
endif()
add_test(NAME layers.check
  COMMAND ${_pm_layers_python} ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.py --src ${PROJECT_SOURCE_DIR}/libphotonmap/src)
add_test(NAME layers.fixture_reaching_up
  COMMAND ${_pm_layers_python} ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.py --src ${CMAKE_CURRENT_SOURCE_DIR}/upward)
set_tests_properties(layers.check layers.fixture_reaching_up PROPERTIES LABELS library TIMEOUT 60
  ENVIRONMENT PYTHONDONTWRITEBYTECODE=1)
set_tests_properties(layers.fixture_reaching_up PROPERTIES
  PASS_REGULAR_EXPRESSION "shading/shading_thing.hpp:3: shading includes scene")
