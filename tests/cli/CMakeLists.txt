# The photonmap CLI as a user runs it (pytest against the built binary): help,
# argument checks before rendering, --quiet, Ctrl-C, info, and the EXR/PNG it
# writes (header attributes read with the PyPI OpenEXR module when present:
# scripts/python-venv.sh installs it for CI).
pm_find_python(PM_CLI_PYTHON "pytest, numpy, OpenEXR")
if(NOT PM_CLI_PYTHON)
  pm_find_python(PM_CLI_PYTHON "pytest")
endif()
if(NOT PM_CLI_PYTHON)
  message(STATUS "cli tests: no Python >= 3.11 with pytest found; set PHOTONMAP_CLIENTS_PYTHON")
  return()
endif()
add_test(NAME cli.pytest
  COMMAND ${PM_CLI_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(cli.pytest PROPERTIES LABELS library TIMEOUT 300
  ENVIRONMENT "PHOTONMAP_CLI=$<TARGET_FILE:photonmap_cli>;PHOTONMAP_SCENES=${PROJECT_SOURCE_DIR}/scenes;PYTHONDONTWRITEBYTECODE=1")
