# Helpers shared by the test suites (header-only).
add_library(lsps_test_support INTERFACE)
target_include_directories(lsps_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
