# The SocketCAN VM bench: real vcan in a qemu VM running Debian's kernel (this machine's kernel has no
# CAN). Registered with label "vm"; the release stage of scripts/test.sh runs it.
if(TARGET lsps_hal_vcan_tests AND TARGET lsps-drive-emu)
  add_test(NAME hal_vcan_vm
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run-vm.sh
            --out ${CMAKE_CURRENT_BINARY_DIR}/hal-vcan --job ${CMAKE_CURRENT_SOURCE_DIR}/guest-hal.sh
            --timeout 200 -- $<TARGET_FILE:lsps_hal_vcan_tests>)
  set_tests_properties(hal_vcan_vm PROPERTIES LABELS vm TIMEOUT 280 RUN_SERIAL TRUE)
endif()

# The HIL training test of issue 6: a short `lsps train` of arm-ik with the can backend against
# lsps-drive-emu (lockstep) on vcan0 in the VM; host-side checks that the curve rises and that no
# frame was lost (check-hil-arm.py). Small on purpose (10 joints, T = 30, 8 rollouts x 12 updates).
if(TARGET lsps AND TARGET lsps-drive-emu)
  add_test(NAME hil_arm_can_vm
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/hil-arm-test.sh ${CMAKE_CURRENT_BINARY_DIR}/hil-arm
            $<TARGET_FILE:lsps> $<TARGET_FILE:lsps-drive-emu> ${PROJECT_SOURCE_DIR}/apps/configs/arm-ik.toml
            10 30 8 12)
  set_tests_properties(hil_arm_can_vm PROPERTIES LABELS vm TIMEOUT 280 RUN_SERIAL TRUE)
endif()

# The NAO HIL test: a tiny nao-stand training (2 iterations x 4 rollouts, 0.5 s episodes) with the
# can backend against lsps-drive-emu --plant nao --sensor-frames on vcan0 in the VM; host-side
# checks that the rewards are finite and come from the sensor frames, and that no frame was lost
# (check-hil-nao.py).
if(TARGET lsps AND TARGET lsps-drive-emu AND TARGET lsps_sim_nao)
  add_test(NAME hil_nao_can_vm
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/hil-nao-test.sh ${CMAKE_CURRENT_BINARY_DIR}/hil-nao
            $<TARGET_FILE:lsps> $<TARGET_FILE:lsps-drive-emu> ${PROJECT_SOURCE_DIR}/apps/configs/nao-stand.toml
            0.5 4 2)
  set_tests_properties(hil_nao_can_vm PROPERTIES LABELS vm TIMEOUT 280 RUN_SERIAL TRUE)
endif()

# The fault-injection test of issue 15: lsps train over vcan against lsps-drive-emu while garbage
# and error frames are sent, the emulator is stopped, killed and restarted; a run stopped with
# SIGTERM and resumed; a run whose disk fills up (a small tmpfs) and is resumed
# (guest-faults.sh, check-faults.py).
if(TARGET lsps AND TARGET lsps-drive-emu)
  add_test(NAME faults_can_vm
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/faults-test.sh ${CMAKE_CURRENT_BINARY_DIR}/faults
            $<TARGET_FILE:lsps> $<TARGET_FILE:lsps-drive-emu> ${PROJECT_SOURCE_DIR}/apps/configs/arm-ik.toml)
  set_tests_properties(faults_can_vm PROPERTIES LABELS vm TIMEOUT 480 RUN_SERIAL TRUE)
endif()
