# ctest driver: runs a firmware image on the emulator (qemu-system-arm, from the toolchain file),
# keeps its semihosting report, and hands the report to the host checker.
#   -DEMULATOR=<cmd|args> -DIMAGE=<elf> -DCHECK=<lsps_fw_check> -DTOLERANCE=<t> -DREPORT=<file>
string(REPLACE "|" ";" emulator "${EMULATOR}")
# qemu writes SYS_WRITE0 (budget image) to stderr and librdimon's stdout to stdout: keep both.
execute_process(COMMAND ${emulator} ${IMAGE} OUTPUT_FILE ${REPORT} ERROR_FILE ${REPORT}
                RESULT_VARIABLE code TIMEOUT 50)
if(NOT code EQUAL 0)
  file(READ ${REPORT} report LIMIT 4000)
  message(FATAL_ERROR "${IMAGE} ended with '${code}' (0 ok, 2 set-up, 3 run, 4 stack, 127 fault)\n${report}")
endif()
execute_process(COMMAND ${CHECK} ${REPORT} ${TOLERANCE} RESULT_VARIABLE code)
if(NOT code EQUAL 0)
  message(FATAL_ERROR "${REPORT} does not match the host run (see above)")
endif()
