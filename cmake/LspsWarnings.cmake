# Warnings as errors on our own code only (third-party headers come in as -isystem).
add_library(lsps_warnings INTERFACE)
target_compile_options(lsps_warnings INTERFACE
  $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Werror -Wshadow -Wnon-virtual-dtor -Wconversion -Wno-sign-conversion>)

# GCC 12 reports false maybe-uninitialized warnings inside its own AVX-512 intrinsic headers when
# Eigen is built with -march=native on an AVX-512 CPU: keep them as warnings for such builds only.
if(LSPS_ARCH_FLAGS)
  target_compile_options(lsps_warnings INTERFACE $<$<COMPILE_LANGUAGE:CXX>:-Wno-error=maybe-uninitialized>)
endif()

# Flags for code that runs on the RT path: no exceptions, no RTTI (rt/ is built and checked this way).
add_library(lsps_rt_flags INTERFACE)
target_compile_options(lsps_rt_flags INTERFACE $<$<COMPILE_LANGUAGE:CXX>:-fno-exceptions -fno-rtti>)

# Helper: a GoogleTest executable registered with ctest.
function(lsps_add_gtest name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main lsps_warnings)
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120
    PROPERTIES TIMEOUT ${ARG_TIMEOUT} LABELS "${ARG_LABELS}")
endfunction()
