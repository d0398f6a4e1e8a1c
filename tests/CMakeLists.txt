include(GoogleTest)
# Cross builds (toolchain/aarch64-linux-gnu.cmake) have no target libgtest: build it from Debian's sources.
option(LSPS_GTEST_FROM_SOURCE "Build GoogleTest from /usr/src/googletest instead of find_package" OFF)
if(LSPS_GTEST_FROM_SOURCE)
  set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
  add_subdirectory(/usr/src/googletest ${CMAKE_BINARY_DIR}/googletest EXCLUDE_FROM_ALL SYSTEM)
else()
  find_package(GTest REQUIRED)
endif()
find_package(Threads REQUIRED)

# Test executables that the tsan stage builds and runs (ctest -L tsan); areas add theirs with
# add_dependencies(lsps_tsan_tests <target>) and label their tests "tsan".
add_custom_target(lsps_tsan_tests)

# Shared test support (allocation probe, statistics helpers).
add_subdirectory(support)

# An area switched off with -DLSPS_BUILD_<AREA>=OFF (e.g. apps/ in the aarch64 cross build) takes its tests along.
foreach(area rt hal learner sim apps vm python)
  string(TOUPPER ${area} AREA_UPPER)
  if(DEFINED LSPS_BUILD_${AREA_UPPER} AND NOT LSPS_BUILD_${AREA_UPPER})
    message(STATUS "tests/${area}: not built (LSPS_BUILD_${AREA_UPPER}=OFF)")
  elseif(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
