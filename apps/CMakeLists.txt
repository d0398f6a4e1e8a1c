# apps/: the lsps command — wiring only (rt, hal, learner, sim); no algorithm lives here.
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Threads REQUIRED)

# The run infrastructure (settings, rollout log, policy files, curve, summary) and the training
# driver, as a library so that tests/apps can exercise every piece without the command line.
add_library(lsps_apps STATIC
  src/crc32.cpp
  src/atomic_file.cpp
  src/settings.cpp
  src/logged_episode.cpp
  src/rollout_log.cpp
  src/policy_file.cpp
  src/learning_curve.cpp
  src/run_summary.cpp
  src/progress.cpp
  src/learner_factory.cpp
  src/learning_session.cpp
  src/arm_rig.cpp
  src/rigs.cpp
  src/rt_thread.cpp
  src/train.cpp
  src/offline_update.cpp
  src/play.cpp
  src/cli.cpp)
target_include_directories(lsps_apps PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lsps_apps
  PUBLIC lsps::rt lsps::learner lsps::sim_arm lsps::alloc_probe Threads::Threads
  PRIVATE tomlplusplus::tomlplusplus CLI11::CLI11 nlohmann_json::nlohmann_json
          $<BUILD_INTERFACE:lsps_warnings>)
if(TARGET lsps_hal)
  target_link_libraries(lsps_apps PUBLIC lsps_hal)
  target_compile_definitions(lsps_apps PUBLIC LSPS_APPS_HAVE_HAL=1)
else()
  target_include_directories(lsps_apps PUBLIC ${PROJECT_SOURCE_DIR}/hal/include)
endif()

# nao-stand needs sim/nao (Simbody); without it lsps still builds, with arm-ik only.
if(TARGET lsps_sim_nao)
  target_sources(lsps_apps PRIVATE src/nao_rig.cpp)
  target_link_libraries(lsps_apps PUBLIC lsps_sim_nao)
  target_compile_definitions(lsps_apps PUBLIC LSPS_APPS_HAVE_NAO=1)
endif()

add_executable(lsps src/main.cpp)
target_link_libraries(lsps PRIVATE lsps_apps $<BUILD_INTERFACE:lsps_warnings>)
install(TARGETS lsps RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY configs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/lsps/configs)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/experiments/CMakeLists.txt)
  add_subdirectory(experiments)
endif()
