# The SocketCAN VM bench: real vcan in a qemu VM running Debian's kernel (this machine's kernel has no
# CAN). Registered with label "vm"; the release stage of scripts/test.sh runs it.
if(TARGET lsps_hal_vcan_tests AND TARGET lsps-drive-emu)
  add_test(NAME hal_vcan_vm
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run-vm.sh
            --out ${CMAKE_CURRENT_BINARY_DIR}/hal-vcan --job ${CMAKE_CURRENT_SOURCE_DIR}/guest-hal.sh
            --timeout 200 -- $<TARGET_FILE:lsps_hal_vcan_tests>)
  set_tests_properties(hal_vcan_vm PROPERTIES LABELS vm TIMEOUT 280 RUN_SERIAL TRUE)
endif()
