# A robot control stack's view of lsps: find the installed package, link lsps::rt into its own
# control callback, and lsps::run to train its own task on its own bus. CI builds this against
# `cmake --install` of the release build (scripts/test.sh).
cmake_minimum_required(VERSION 3.25)
project(lsps_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(lsps 0.1 REQUIRED)
# Every library target of the package is there for a stack that wants more than the RT core.
foreach(t rt hal learner store run sim)
  if(NOT TARGET lsps::${t})
    message(FATAL_ERROR "the installed lsps package has no lsps::${t}")
  endif()
endforeach()
add_executable(control_callback control_callback.cpp)
target_link_libraries(control_callback PRIVATE lsps::rt)
target_compile_options(control_callback PRIVATE -Wall -Wextra -Werror -fno-exceptions -fno-rtti)
enable_testing()
add_test(NAME consumer_control_callback COMMAND control_callback)

# Its own robot (a bus lsps does not ship) and task (3-joint reaching), trained through lsps::run.
add_executable(reach3 reach3.cpp)
target_link_libraries(reach3 PRIVATE lsps::run)
target_compile_options(reach3 PRIVATE -Wall -Wextra -Werror)
add_test(NAME consumer_reach3_learns COMMAND reach3)
