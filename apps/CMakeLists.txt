# apps/: the lsps command — wiring only (rt, hal, learner, sim); no algorithm lives here.
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Threads REQUIRED)

# The command's own parts (settings, the composition of rigs, the learner factory, the
# subcommands) as a library, so that tests/apps reach them without the command line. The run
# itself (threads, run folder, summary) is lsps::run; the tasks and plants are sim/'s.
add_library(lsps_apps STATIC
  src/settings.cpp
  src/learner_factory.cpp
  src/arm_rig.cpp
  src/rigs.cpp
  src/train.cpp
  src/offline_update.cpp
  src/play.cpp
  src/sweep_commands.cpp
  src/cli.cpp)
target_include_directories(lsps_apps PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lsps_apps
  PUBLIC lsps::run lsps::sweep lsps::store lsps::learner lsps::sim_arm lsps::hal Threads::Threads
  PRIVATE tomlplusplus::tomlplusplus CLI11::CLI11 nlohmann_json::nlohmann_json
          $<BUILD_INTERFACE:lsps_warnings>)
target_compile_definitions(lsps_apps PUBLIC LSPS_APPS_HAVE_HAL=1)

# nao-stand needs sim/nao (Simbody); without it lsps still builds, with arm-ik only.
if(TARGET lsps_sim_nao)
  target_sources(lsps_apps PRIVATE src/nao_rig.cpp)
  target_link_libraries(lsps_apps PUBLIC lsps_sim_nao lsps::drive_emulator)
  target_compile_definitions(lsps_apps PUBLIC LSPS_APPS_HAVE_NAO=1)
endif()

# Under mpirun, `lsps train` spreads one run over the job's ranks (run/mpi).
if(TARGET lsps_run_mpi)
  target_sources(lsps_apps PRIVATE src/mpi_job.cpp)
  target_link_libraries(lsps_apps PUBLIC lsps::run_mpi)
  target_compile_definitions(lsps_apps PUBLIC LSPS_APPS_HAVE_MPI=1)
endif()

add_executable(lsps src/main.cpp)
target_link_libraries(lsps PRIVATE lsps_apps $<BUILD_INTERFACE:lsps_warnings>)
install(TARGETS lsps RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY configs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/lsps/configs)

# lsps-experiment: the paper's Fig. 3 / Fig. 4 (learner/experiments) on sim/arm's planar arm
# (apps/include/lsps/apps/circle_task.hpp is the wiring between the two).
add_executable(lsps-experiment src/experiment_main.cpp)
target_include_directories(lsps-experiment PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lsps-experiment PRIVATE lsps_experiments lsps::sim_arm CLI11::CLI11 lsps_warnings)
install(TARGETS lsps-experiment RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
