# python/: the lsps Python package — a front end like apps/ (wiring only: every algorithm, file
# format and run is the C++ library's). `import lsps` gives the native module _lsps (pybind11) and
# the package's pure-Python part (lsps/__init__.py: curve and summary readers, train()).
#
# Built against Debian's python3 (/usr/bin/python3, where python3-numpy and pybind11 live), not
# whatever python3 comes first on PATH. Not built with sanitizers: an instrumented extension cannot
# be loaded into Debian's uninstrumented interpreter without preloading the sanitizer runtime.
set(LSPS_PYTHON_EXECUTABLE "/usr/bin/python3" CACHE FILEPATH "The Python the module is built for")
if(CMAKE_CXX_FLAGS MATCHES "-fsanitize")
  message(STATUS "lsps: python/ skipped in a sanitizer build")
  return()
endif()
if(NOT TARGET lsps_apps)
  message(STATUS "lsps: python/ skipped (needs apps/: the settings, the learner factory and the rigs)")
  return()
endif()
set(Python_EXECUTABLE "${LSPS_PYTHON_EXECUTABLE}")
find_package(Python 3.9 COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.10 CONFIG QUIET)
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  message(STATUS "lsps: python/ skipped (needs python3-dev and pybind11-dev)")
  return()
endif()
find_package(tomlplusplus REQUIRED)

# The package in the build tree: build/<preset>/python/lsps/{__init__.py, _lsps*.so}; tests put
# build/<preset>/python on PYTHONPATH.
set(LSPS_PYTHON_PACKAGE_DIR ${CMAKE_CURRENT_BINARY_DIR}/lsps)
pybind11_add_module(lsps_python MODULE NO_EXTRAS
  src/module.cpp src/errors.cpp src/settings.cpp src/learners.cpp src/tasks.cpp src/store.cpp src/train.cpp src/sweeps.cpp)
set_target_properties(lsps_python PROPERTIES OUTPUT_NAME _lsps
  LIBRARY_OUTPUT_DIRECTORY ${LSPS_PYTHON_PACKAGE_DIR})
target_link_libraries(lsps_python PRIVATE lsps_apps tomlplusplus::tomlplusplus lsps_warnings)
foreach(f __init__.py)
  configure_file(lsps/${f} ${LSPS_PYTHON_PACKAGE_DIR}/${f} COPYONLY)
endforeach()

# Installed as a site-packages folder under the prefix: PREFIX/lib/pythonX.Y/site-packages/lsps.
set(LSPS_PYTHON_INSTALL_DIR
    "${CMAKE_INSTALL_LIBDIR}/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/site-packages/lsps"
    CACHE STRING "Where the lsps Python package is installed, relative to the prefix")
install(TARGETS lsps_python LIBRARY DESTINATION ${LSPS_PYTHON_INSTALL_DIR})
install(FILES lsps/__init__.py DESTINATION ${LSPS_PYTHON_INSTALL_DIR})
