# sim/drive_emulator: MIT-mode drives emulated on CAN interfaces (lsps-drive-emu), with a plant
# interface behind them (DampedInertiaPlant first; the Simbody NAO plugs in through plant_factory).
add_library(lsps_drive_emulator
  src/damped_inertia_plant.cpp
  src/drive_emulator.cpp
  src/plant_factory.cpp)
add_library(lsps::drive_emulator ALIAS lsps_drive_emulator)
set_target_properties(lsps_drive_emulator PROPERTIES EXPORT_NAME drive_emulator)
target_include_directories(lsps_drive_emulator PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lsps_drive_emulator PUBLIC lsps::hal PRIVATE $<BUILD_INTERFACE:lsps_warnings>)

find_package(CLI11 REQUIRED)
add_executable(lsps-drive-emu src/main.cpp)
target_link_libraries(lsps-drive-emu PRIVATE lsps_drive_emulator CLI11::CLI11 lsps_warnings)
# Plant "nao": the Simbody NAO (sim/nao) behind the drives. In the program only, so the emulator
# library itself never depends on Simbody; the source registers the plant before main().
if(TARGET lsps_sim_nao)
  target_sources(lsps-drive-emu PRIVATE src/nao_drive_plant.cpp)
  target_link_libraries(lsps-drive-emu PRIVATE lsps_sim_nao)
endif()

install(TARGETS lsps_drive_emulator lsps-drive-emu EXPORT lspsTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/lsps/sim DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/lsps)
