include(GoogleTest)
find_package(GTest REQUIRED)
find_package(Threads REQUIRED)

# Test executables that the tsan stage builds and runs (ctest -L tsan); areas add theirs with
# add_dependencies(lsps_tsan_tests <target>) and label their tests "tsan".
add_custom_target(lsps_tsan_tests)

# Shared test support (allocation probe, statistics helpers).
add_subdirectory(support)

foreach(area rt hal learner sim apps vm)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
