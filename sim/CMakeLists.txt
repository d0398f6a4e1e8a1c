# sim/: plants and tasks on the far side of the HAL. Each part is its own sub-folder.
# sim/nao needs Simbody; the aarch64 cross build (toolchain/) has no arm64 Simbody and sets this OFF.
option(LSPS_BUILD_SIM_NAO "Build sim/nao (needs Simbody)" ON)
foreach(part arm nao drive_emulator)
  if(part STREQUAL "nao" AND NOT LSPS_BUILD_SIM_NAO)
    continue()
  endif()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
