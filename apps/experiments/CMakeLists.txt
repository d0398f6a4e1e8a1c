# apps/experiments: the paper's Fig. 3/4 experiments — a library (so the lsps CLI can call them)
# and the lsps-experiment command.
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
add_library(lsps_experiments STATIC
  src/arm_runner.cpp src/algorithms.cpp src/figures.cpp src/defaults.cpp src/parallel.cpp src/plot.cpp)
add_library(lsps::experiments ALIAS lsps_experiments)
target_include_directories(lsps_experiments PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(lsps_experiments PUBLIC lsps::learner lsps::sim_arm Threads::Threads
  PRIVATE $<BUILD_INTERFACE:lsps_warnings>)

add_executable(lsps-experiment src/main.cpp)
target_link_libraries(lsps-experiment PRIVATE lsps_experiments CLI11::CLI11 lsps_warnings)
install(TARGETS lsps-experiment RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
