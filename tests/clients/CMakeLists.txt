# Client tests (pytest): the Python client and CLI (unit + against a real
# photonmapd), the C++ example against the installed library, and the web
# viewer in headless Chromium. Each test that needs something missing
# (photonmapd, chromium, selenium) exits 77 and shows as "Not Run".

pm_find_python(PM_PYTEST_PYTHON "pytest")
pm_find_python(PM_BROWSER_PYTHON "pytest, selenium")
if(NOT PM_PYTEST_PYTHON)
  message(STATUS "client tests: no Python >= 3.11 with pytest found; set PHOTONMAP_CLIENTS_PYTHON")
  return()
endif()
if(NOT PM_BROWSER_PYTHON)
  set(PM_BROWSER_PYTHON "${PM_PYTEST_PYTHON}") # the test then skips, naming selenium
endif()

set(pm_client_env
  PHOTONMAP_BUILD_DIR=${CMAKE_BINARY_DIR}
  PHOTONMAP_SKIP_RC=77
  PYTHONDONTWRITEBYTECODE=1)
if(TARGET photonmapd)
  list(APPEND pm_client_env PHOTONMAPD=$<TARGET_FILE:photonmapd>)
endif()

file(GLOB pm_python_client_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_python_*.py)
set(pm_pytest -m pytest -q -p no:cacheprovider --rootdir=${CMAKE_CURRENT_SOURCE_DIR})

add_test(NAME clients_python
  COMMAND ${PM_PYTEST_PYTHON} ${pm_pytest} ${pm_python_client_tests}
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
add_test(NAME clients_cpp_example
  COMMAND ${PM_PYTEST_PYTHON} ${pm_pytest} ${CMAKE_CURRENT_SOURCE_DIR}/test_cpp_example.py
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
add_test(NAME browser_web_viewer
  COMMAND ${PM_BROWSER_PYTHON} ${pm_pytest} ${CMAKE_CURRENT_SOURCE_DIR}/test_web_viewer.py
          ${CMAKE_CURRENT_SOURCE_DIR}/test_web_viewer_token.py
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})

set_tests_properties(clients_python clients_cpp_example PROPERTIES LABELS clients)
set_tests_properties(browser_web_viewer PROPERTIES LABELS "clients;browser")
set_tests_properties(clients_python clients_cpp_example browser_web_viewer PROPERTIES
  ENVIRONMENT "${pm_client_env}"
  SKIP_RETURN_CODE 77
  TIMEOUT 300)
# Both start a photonmapd that renders on every core: not at the same time.
set_tests_properties(clients_python browser_web_viewer PROPERTIES RESOURCE_LOCK photonmapd_clients)
