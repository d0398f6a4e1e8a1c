cmake_minimum_required(VERSION 3.25)
project(lsps VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Latent space policy search (PePPcEr) on a real-time robot controller")

# C++17, not 20: Simbody 3.7's headers do not compile as C++20 with GCC 12.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(LSPS_BUILD_TESTS "Build the GoogleTest suites" ON)
option(LSPS_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(LSPS_BUILD_SIM "Build sim/ (needs Simbody)" ON)
option(LSPS_BUILD_APPS "Build the lsps command" ON)
option(LSPS_BUILD_LEARNER "Build learner/" ON)
option(LSPS_BUILD_HAL "Build hal/" ON)
option(LSPS_BUILD_RUN "Build run/ (the learning-run library; needs hal/ and learner/)" ON)
option(LSPS_BUILD_PYTHON "Build python/ (import lsps; needs pybind11-dev, python3-dev; not in sanitizer builds)" ON)

# Target-specific code generation for a robot's own CPU (e.g. "-march=native" on the controller,
# "-mcpu=cortex-a72" for a Raspberry Pi 4). Empty by default so builds run on any x86-64.
set(LSPS_ARCH_FLAGS "" CACHE STRING "Extra code-generation flags for our targets, e.g. -march=native")
if(LSPS_ARCH_FLAGS)
  separate_arguments(_lsps_arch UNIX_COMMAND "${LSPS_ARCH_FLAGS}")
  add_compile_options(${_lsps_arch})
endif()

include(GNUInstallDirs)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(LspsWarnings)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

# The folders, in the direction the includes point (see docs/architecture.md).
add_subdirectory(rt)
foreach(dir hal learner run sim apps python)
  string(TOUPPER ${dir} DIR_UPPER)
  if(LSPS_BUILD_${DIR_UPPER} AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

if(LSPS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(LSPS_BUILD_BENCH AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()

include(LspsInstall)
