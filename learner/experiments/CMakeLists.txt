# learner/experiments: the paper's Fig. 3/4 experiments as a library (rt/ and learner/ only; the
# task comes in as functions, see episode_runner.hpp). The lsps-experiment command is apps/'s.
find_package(Threads REQUIRED)
add_library(lsps_experiments STATIC
  src/episode_runner.cpp src/algorithms.cpp src/figures.cpp src/defaults.cpp src/parallel.cpp src/plot.cpp)
add_library(lsps::experiments ALIAS lsps_experiments)
target_include_directories(lsps_experiments PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(lsps_experiments PUBLIC lsps::learner Threads::Threads PRIVATE $<BUILD_INTERFACE:lsps_warnings>)
