# sim/arm: the planar arm and the circle-tracking task (pure kinematics; no Simbody).
add_library(lsps_sim_arm STATIC src/planar_arm.cpp src/circle_tracking.cpp src/arm_task.cpp)
add_library(lsps::sim_arm ALIAS lsps_sim_arm)
set_target_properties(lsps_sim_arm PROPERTIES EXPORT_NAME sim_arm)
target_include_directories(lsps_sim_arm PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lsps_sim_arm PUBLIC Eigen3::Eigen lsps::hal PRIVATE $<BUILD_INTERFACE:lsps_warnings>)
target_compile_features(lsps_sim_arm PUBLIC cxx_std_17)
install(TARGETS lsps_sim_arm EXPORT lspsTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
