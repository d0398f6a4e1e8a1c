# sim/: plants and tasks on the far side of the HAL. Each part is its own sub-folder.
foreach(part arm nao drive_emulator)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
