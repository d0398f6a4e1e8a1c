# hal/ and drive-emulator tests that need no kernel CAN (socketpair double, codec, log, plant).
lsps_add_gtest(lsps_hal_unit_tests
  SOURCES test_mit_protocol.cpp test_mit_codec.cpp test_socketpair_bus.cpp test_candump_log.cpp test_mit_joint_bus.cpp
          test_damped_inertia_plant.cpp
  LIBS lsps::hal lsps::drive_emulator
  TIMEOUT 120)

# RT properties: allocation probe, a drive thread, the executor. Also run under the tsan preset.
lsps_add_gtest(lsps_hal_rt_tests
  SOURCES test_bus_rt.cpp
  LIBS lsps::hal lsps::drive_emulator lsps::rt lsps::alloc_probe Threads::Threads
  LABELS tsan
  TIMEOUT 120)
add_dependencies(lsps_tsan_tests lsps_hal_rt_tests)

# Needs real SocketCAN (vcan0, vcan1): run by the VM bench (tests/vm), never by the dev stage.
add_executable(lsps_hal_vcan_tests test_vcan_bus.cpp)
target_link_libraries(lsps_hal_vcan_tests PRIVATE lsps::hal lsps::drive_emulator lsps::rt
  GTest::gtest GTest::gtest_main lsps_warnings Threads::Threads)
target_compile_definitions(lsps_hal_vcan_tests PRIVATE LSPS_DRIVE_EMU="$<TARGET_FILE:lsps-drive-emu>")
add_dependencies(lsps_hal_vcan_tests lsps-drive-emu)

# libFuzzer target for the frame decoders (clang only; built by tests/stages/hal-fuzz.sh).
