# sim/drive_emulator tests that need no kernel CAN: the sensor-frame codec (sim/drive_emulator/.../sensor_protocol.hpp)
# against the README's bytes, the emulator's sensor channel and reset frame over socketpair, and the
# "nao" plant adapter against a NaoPlant stepped directly.
lsps_add_gtest(lsps_drive_emulator_sensor_tests
  SOURCES test_sensor_protocol.cpp test_sensor_channel.cpp
  LIBS lsps::hal lsps::drive_emulator
  TIMEOUT 60)
if(TARGET lsps_sim_nao)
  lsps_add_gtest(lsps_drive_emulator_nao_tests
    SOURCES test_nao_drive_plant.cpp ${PROJECT_SOURCE_DIR}/sim/drive_emulator/src/nao_drive_plant.cpp
    LIBS lsps::hal lsps::drive_emulator lsps::sim
    LABELS sim
    TIMEOUT 120)
endif()
