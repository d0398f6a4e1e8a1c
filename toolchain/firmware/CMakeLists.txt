# toolchain/firmware: the rt executor as a bare-metal Cortex-M7 image, run on qemu's mps2-an500.
# A project of its own (the rest of lsps is built for hosts): configure it with the toolchain file,
#   cmake -S toolchain/firmware -B build/cortex-m7 -DCMAKE_TOOLCHAIN_FILE=toolchain/arm-none-eabi-cortex-m7.cmake
# Two images from the same code: lsps_fw_budget.elf (no printf, no newlib I/O: links into exactly
# 32 KiB flash / 16 KiB RAM or fails) and lsps_fw_demo.elf (newlib printf over librdimon). A host
# program (host/, built with the host compiler as an ExternalProject) runs the same scenario in
# float and double and checks the images' reports against it.
cmake_minimum_required(VERSION 3.25)
project(lsps_firmware LANGUAGES C CXX)

if(NOT CMAKE_CROSSCOMPILING)
  message(FATAL_ERROR "toolchain/firmware is a Cortex-M7 image: configure it with "
                      "-DCMAKE_TOOLCHAIN_FILE=<lsps>/toolchain/arm-none-eabi-cortex-m7.cmake")
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(LSPS_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../..)
include(${LSPS_ROOT}/cmake/LspsWarnings.cmake)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_program(LSPS_ARM_SIZE arm-none-eabi-size REQUIRED)
find_program(LSPS_ARM_NM arm-none-eabi-nm REQUIRED)
find_package(Python3 REQUIRED COMPONENTS Interpreter)

set(LSPS_FW_STEPS 8 CACHE STRING "T, steps per episode (the RAM-bound capacity, see README)")
set(LSPS_FW_STACK_RESERVE 2048 CACHE STRING "Bytes of RAM reserved for the stack")
set(LSPS_FW_TOLERANCE 1e-5 CACHE STRING "Allowed |chip - host| / max(1, |host|) per reported value")

# What both images compile with: rt's headers only (no rt/src/realtime.cpp, which is POSIX), Eigen,
# NDEBUG (an Eigen assertion would pull in newlib's assert, i.e. fiprintf), and per-function stack
# usage (.su) and call graphs (.ci) for the stack report.
add_library(lsps_fw_common INTERFACE)
target_include_directories(lsps_fw_common INTERFACE ${LSPS_ROOT}/rt/include ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lsps_fw_common INTERFACE Eigen3::Eigen lsps_warnings)
target_compile_definitions(lsps_fw_common INTERFACE NDEBUG LSPS_FW_STEPS=${LSPS_FW_STEPS})
target_compile_options(lsps_fw_common INTERFACE -fstack-usage -fcallgraph-info=su)
target_link_options(lsps_fw_common INTERFACE -nostartfiles -L${CMAKE_CURRENT_SOURCE_DIR}
  -Wl,--defsym=__stack_reserve=${LSPS_FW_STACK_RESERVE})

function(lsps_fw_image name)
  cmake_parse_arguments(ARG "" "LINKER_SCRIPT" "SOURCES;DEFINITIONS;LINK_OPTIONS" ${ARGN})
  add_executable(${name} main.cpp startup.c semihost.c atomic64.c ${ARG_SOURCES})
  set_target_properties(${name} PROPERTIES SUFFIX .elf
    LINK_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${ARG_LINKER_SCRIPT};${CMAKE_CURRENT_SOURCE_DIR}/sections.ld")
  target_link_libraries(${name} PRIVATE lsps_fw_common)
  target_compile_definitions(${name} PRIVATE ${ARG_DEFINITIONS})
  target_link_options(${name} PRIVATE -T${ARG_LINKER_SCRIPT} -Wl,-Map=$<TARGET_FILE_DIR:${name}>/${name}.map
    ${ARG_LINK_OPTIONS})
  add_custom_command(TARGET ${name} POST_BUILD COMMAND ${LSPS_ARM_SIZE} $<TARGET_FILE:${name}>)
endfunction()

# The budget image: the executor, the sampler, the bus and the report, and nothing of newlib but
# libm and the mem* routines. There is no _sbrk in it, so a reachable malloc would not even link.
lsps_fw_image(lsps_fw_budget LINKER_SCRIPT memory_budget.ld SOURCES writer_semihost.cpp errno.c)

# The demo image: the same with newlib's printf over librdimon (heap between .bss and the stack).
lsps_fw_image(lsps_fw_demo LINKER_SCRIPT memory_board.ld SOURCES writer_printf.cpp
  DEFINITIONS LSPS_FW_RDIMON LINK_OPTIONS --specs=rdimon.specs)

# The host reference and checker, built with the host's compiler (no toolchain file passed on).
include(ExternalProject)
ExternalProject_Add(lsps_fw_host_check
  SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/host
  BINARY_DIR ${CMAKE_CURRENT_BINARY_DIR}/host
  CMAKE_ARGS -DCMAKE_BUILD_TYPE=Release -DLSPS_FW_STEPS=${LSPS_FW_STEPS}
  INSTALL_COMMAND ""
  BUILD_ALWAYS ON)
set(LSPS_FW_CHECK ${CMAKE_CURRENT_BINARY_DIR}/host/lsps_fw_check)
add_dependencies(lsps_fw_budget lsps_fw_host_check)

enable_testing()
# Each image runs on qemu (the emulator from the toolchain file); the host checker compares its
# report with the host's float and double runs of the same scenario, value by value.
string(REPLACE ";" "|" emulator "${CMAKE_CROSSCOMPILING_EMULATOR}")
foreach(image lsps_fw_budget lsps_fw_demo)
  add_test(NAME ${image}.matches_host
    COMMAND ${CMAKE_COMMAND} -DEMULATOR=${emulator} -DIMAGE=$<TARGET_FILE:${image}>
            -DCHECK=${LSPS_FW_CHECK} -DTOLERANCE=${LSPS_FW_TOLERANCE}
            -DREPORT=${CMAKE_CURRENT_BINARY_DIR}/${image}.report.txt
            -P ${CMAKE_CURRENT_SOURCE_DIR}/run_and_check.cmake)
  set_tests_properties(${image}.matches_host PROPERTIES TIMEOUT 60 LABELS cross)
endforeach()

# Sizes, heap and stack of the budget image (and the demo image as the positive control: it must
# show malloc, or the heap check could not tell).
add_test(NAME lsps_fw_budget.footprint
  COMMAND ${CMAKE_COMMAND} -DSIZE=${LSPS_ARM_SIZE} -DNM=${LSPS_ARM_NM} -DPYTHON=${Python3_EXECUTABLE}
          -DSTACK_SCRIPT=${CMAKE_CURRENT_SOURCE_DIR}/stack_usage.py
          -DBUDGET=$<TARGET_FILE:lsps_fw_budget> -DDEMO=$<TARGET_FILE:lsps_fw_demo>
          -DCALLGRAPH_DIR=${CMAKE_CURRENT_BINARY_DIR}/CMakeFiles/lsps_fw_budget.dir
          -DSTACK_RESERVE=${LSPS_FW_STACK_RESERVE} -DFLASH_LIMIT=32768 -DRAM_LIMIT=16384
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_footprint.cmake)
set_tests_properties(lsps_fw_budget.footprint PROPERTIES TIMEOUT 60 LABELS cross)
