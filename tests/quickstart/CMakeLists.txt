# The README's quick start, run verbatim (pytest): its blocks extracted from
# README.md and pasted into sh and into bash, as a user that is not root, with
# a fresh HOME, in a fresh copy of the sources; it builds and installs the
# library, CLI and service itself, serves on 127.0.0.1:8080 and pip-installs
# the Python client from PyPI. Skipped ("Not Run", exit 77, reason printed)
# when port 8080 is taken or PyPI cannot be reached.
pm_find_python(PM_QUICKSTART_PYTHON "pytest")
if(NOT PM_QUICKSTART_PYTHON)
  message(STATUS "quickstart test: no Python >= 3.11 with pytest found; set PHOTONMAP_CLIENTS_PYTHON")
  return()
endif()
add_test(NAME quickstart.readme
  COMMAND ${PM_QUICKSTART_PYTHON} -m pytest -q -rs -s -p no:cacheprovider
          --rootdir=${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/test_quickstart.py
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
# The compiler cache of the quick-start user, kept in this build directory
# between runs (the first build compiles everything, later ones hit it).
set_tests_properties(quickstart.readme PROPERTIES
  LABELS quickstart
  ENVIRONMENT "PHOTONMAP_SKIP_RC=77;PYTHONDONTWRITEBYTECODE=1;PHOTONMAP_QUICKSTART_CCACHE_DIR=${CMAKE_CURRENT_BINARY_DIR}/ccache"
  SKIP_RETURN_CODE 77
  RUN_SERIAL TRUE # it builds on every core and holds 127.0.0.1:8080
  TIMEOUT 5700)
