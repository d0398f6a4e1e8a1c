# Bare-metal Cortex-M7 (Debian gcc-arm-none-eabi + newlib), for toolchain/firmware/: no OS, no
# exceptions, no RTTI, hardware floating point (FPv5, double-precision registers D0-D15). Use with
#   cmake -S toolchain/firmware -B build/cortex-m7 -DCMAKE_TOOLCHAIN_FILE=toolchain/arm-none-eabi-cortex-m7.cmake
# (toolchain/test-cortex-m7.sh does exactly this). The image runs on qemu's mps2-an500 board.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)

set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)
# There is nothing to run a test program on at configure time: check the compilers by a library.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

# The flags are explicit and complete (CMake's Release would append -O3): -O2, sections per function
# and object so that --gc-sections drops everything the firmware does not reach.
set(LSPS_CORTEX_M7_ARCH "-mcpu=cortex-m7 -mthumb -mfloat-abi=hard -mfpu=fpv5-d16")
set(CMAKE_C_FLAGS_INIT "${LSPS_CORTEX_M7_ARCH} -O2 -ffunction-sections -fdata-sections")
set(CMAKE_CXX_FLAGS_INIT
    "${LSPS_CORTEX_M7_ARCH} -O2 -ffunction-sections -fdata-sections -fno-exceptions -fno-rtti -fno-threadsafe-statics")
set(CMAKE_ASM_FLAGS_INIT "${LSPS_CORTEX_M7_ARCH}")
set(CMAKE_EXE_LINKER_FLAGS_INIT "${LSPS_CORTEX_M7_ARCH} -Wl,--gc-sections")
foreach(config DEBUG RELEASE RELWITHDEBINFO MINSIZEREL)
  set(CMAKE_C_FLAGS_${config}_INIT "")
  set(CMAKE_CXX_FLAGS_${config}_INIT "")
endforeach()

set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
# Eigen is header-only: the host's copy serves the target.
set(Eigen3_DIR /usr/share/eigen3/cmake CACHE PATH "Eigen's CMake package (host copy, header-only)")

# ctest runs each firmware image on qemu's Cortex-M7 board with semihosting: the image's exit code
# (main's return value, via SYS_EXIT_EXTENDED) becomes qemu's.
set(CMAKE_CROSSCOMPILING_EMULATOR
    "qemu-system-arm;-M;mps2-an500;-nographic;-monitor;none;-semihosting-config;enable=on,target=native;-kernel")
