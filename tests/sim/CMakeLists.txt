# sim/ tests: the NAO model, its physics, the task. (sim/arm and sim/drive_emulator add their own.)
if(TARGET lsps_sim_nao)
  lsps_add_gtest(lsps_sim_nao_model_test SOURCES nao_model_test.cpp LIBS lsps::sim LABELS sim TIMEOUT 120)
  lsps_add_gtest(lsps_sim_nao_physics_test SOURCES nao_physics_test.cpp LIBS lsps::sim LABELS sim TIMEOUT 240)
  lsps_add_gtest(lsps_sim_nao_constants_test SOURCES nao_constants_test.cpp LIBS lsps::sim LABELS sim TIMEOUT 120)
  lsps_add_gtest(lsps_sim_one_leg_stand_test SOURCES one_leg_stand_test.cpp LIBS lsps::sim LABELS sim tsan TIMEOUT 240)
  if(TARGET lsps_run)
    # The runner's episode against the training run's RT side (the rig's model is lsps::run's).
    lsps_add_gtest(lsps_sim_one_leg_stand_episode_test SOURCES one_leg_stand_episode_test.cpp
                   LIBS lsps::sim lsps::run LABELS sim TIMEOUT 240)
  endif()
  lsps_add_gtest(lsps_sim_plant_bus_test SOURCES plant_bus_test.cpp LIBS lsps::sim LABELS sim tsan TIMEOUT 120)
  lsps_add_gtest(lsps_sim_filmstrip_test SOURCES filmstrip_test.cpp LIBS lsps::sim LABELS sim TIMEOUT 120)
  # Visualizer filmstrip: needs Xvfb + Mesa + ImageMagick, ~15 s: release only.
  lsps_add_gtest(lsps_sim_filmstrip_visualizer_test SOURCES filmstrip_visualizer_test.cpp LIBS lsps::sim LABELS release TIMEOUT 180)
  add_dependencies(lsps_tsan_tests lsps_sim_one_leg_stand_test lsps_sim_plant_bus_test)
endif()
# Other sim/ parts keep their tests in their own sub-folders here.
foreach(part arm drive_emulator)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
