# A robot control stack's view of lsps: find the installed package and link lsps::rt. CI builds
# this against `cmake --install` of the release build (scripts/test.sh).
cmake_minimum_required(VERSION 3.25)
project(lsps_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(lsps 0.1 REQUIRED)
# Every library target of the package is there for a stack that wants more than the RT core.
foreach(t rt hal learner sim)
  if(NOT TARGET lsps::${t})
    message(FATAL_ERROR "the installed lsps package has no lsps::${t}")
  endif()
endforeach()
add_executable(control_callback control_callback.cpp)
target_link_libraries(control_callback PRIVATE lsps::rt)
target_compile_options(control_callback PRIVATE -Wall -Wextra -Werror -fno-exceptions -fno-rtti)
enable_testing()
add_test(NAME consumer_control_callback COMMAND control_callback)
