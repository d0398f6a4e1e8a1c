# learner/: the non-real-time learning algorithms (PePPcEr, PoWER, CMA-ES), the episode schedule
# (LearningSession) and, in store/, the run-folder files. May include rt/ only.
add_library(lsps_learner STATIC
  src/weighting.cpp
  src/em_steps.cpp
  src/ard.cpp
  src/reward_weighted.cpp
  src/peppcer.cpp
  src/power.cpp
  src/ppca.cpp
  src/cmaes.cpp
  src/cmaes_learner.cpp
  src/logged_episode.cpp
  src/learning_session.cpp)
add_library(lsps::learner ALIAS lsps_learner)
set_target_properties(lsps_learner PROPERTIES EXPORT_NAME learner)
target_include_directories(lsps_learner PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lsps_learner PUBLIC lsps::rt Eigen3::Eigen PRIVATE $<BUILD_INTERFACE:lsps_warnings>)
target_compile_features(lsps_learner PUBLIC cxx_std_17)

install(TARGETS lsps_learner EXPORT lspsTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

add_subdirectory(store)
add_subdirectory(experiments)
