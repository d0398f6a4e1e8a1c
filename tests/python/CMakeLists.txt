# The Python package's tests (pytest from Debian's python3-pytest), run by the release stage: they
# import lsps from the build tree and run the lsps command beside it (the Python and C++ paths must
# give the same policy), so they need both.
if(NOT TARGET lsps_python)
  message(STATUS "tests/python: not built (no lsps_python target: see python/CMakeLists.txt)")
  return()
endif()
add_test(NAME python_tests
  COMMAND ${LSPS_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(python_tests PROPERTIES LABELS "release;python" TIMEOUT 900
  ENVIRONMENT "PYTHONPATH=$<TARGET_FILE_DIR:lsps_python>/..;LSPS_COMMAND=$<TARGET_FILE:lsps>;LSPS_SOURCE_DIR=${PROJECT_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1")
