# sim/nao: the Simbody NAO H25 plant, the plant bus, the one-leg-stand task, the filmstrip.
if(NOT TARGET lsps_hal)
  message(STATUS "sim/nao is not built: it needs hal/ (LSPS_BUILD_HAL)")
  return()
endif()
find_package(Simbody REQUIRED CONFIG)
find_package(Threads REQUIRED)

set(LSPS_NAO_DATA_SOURCE_DIR ${PROJECT_SOURCE_DIR}/sim/data/nao)
set(LSPS_NAO_DATA_INSTALL_DIR ${CMAKE_INSTALL_FULL_DATADIR}/lsps/nao)

# Everything that includes Simbody (the library's sources, tests of its internals in sim/nao/src):
# Simbody's include path (cached, as find_package's variables do not reach other folders) and
# libraries, and -UNDEBUG: Debian built Simbody without NDEBUG, and client code with -DNDEBUG has
# different class layouts and crashes in realizeTopology(). -UNDEBUG turns Eigen's index and size
# checks back on as well; in the stepper's per-step matrix code (the implicit contact terms, the
# 30 x 30 Cholesky) they cost about a tenth of a step, so they stay in Debug builds only, as in the
# rest of the project.
set(LSPS_SIMBODY_INCLUDE_DIR ${Simbody_INCLUDE_DIR} CACHE INTERNAL "Simbody headers, for sim/nao internals")
function(lsps_sim_nao_internal target)
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/sim/nao/src)
  target_include_directories(${target} SYSTEM PRIVATE ${LSPS_SIMBODY_INCLUDE_DIR})
  target_compile_options(${target} PRIVATE -UNDEBUG)
  target_compile_definitions(${target} PRIVATE $<$<NOT:$<CONFIG:Debug>>:EIGEN_NO_DEBUG>)
  target_link_libraries(${target} PRIVATE SimTKsimbody SimTKmath SimTKcommon)
endfunction()

add_library(lsps_sim_nao STATIC
  src/nao_data.cpp
  src/ground_contact.cpp
  src/mass_matrix.cpp
  src/servo_force.cpp
  src/nao_model.cpp
  src/nao_plant.cpp
  src/nao_constants.cpp
  src/one_leg_stand.cpp
  src/one_leg_stand_task.cpp
  src/plant_bus.cpp
  src/filmstrip.cpp
  src/filmstrip_headless.cpp
  src/filmstrip_visualizer.cpp)
add_library(lsps::sim ALIAS lsps_sim_nao)
set_target_properties(lsps_sim_nao PROPERTIES EXPORT_NAME sim)
target_include_directories(lsps_sim_nao PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# The public headers carry no Simbody type (pimpl), so users need neither Simbody's include path
# nor -UNDEBUG; the library's own sources do.
lsps_sim_nao_internal(lsps_sim_nao)  # Simbody's headers, flags and libraries (above)
target_compile_definitions(lsps_sim_nao PRIVATE
  LSPS_NAO_DATA_DIR="${LSPS_NAO_DATA_SOURCE_DIR}"
  LSPS_NAO_INSTALLED_DATA_DIR="${LSPS_NAO_DATA_INSTALL_DIR}")
target_link_libraries(lsps_sim_nao
  PUBLIC lsps::rt Threads::Threads
  PRIVATE $<BUILD_INTERFACE:lsps_warnings>)
# hal: the offline runner ticks the executor through hal::ControlStep (the RT loop's own per-tick
# glue); nao_can_bus.hpp is the controller's side of the drive emulator's sensor frames.
target_link_libraries(lsps_sim_nao PUBLIC lsps_hal lsps_drive_emulator)
target_compile_features(lsps_sim_nao PUBLIC cxx_std_17)

add_subdirectory(tools)

# Installed with the package (find_package(lsps) then links lsps::sim; the config finds Simbody).
install(TARGETS lsps_sim_nao EXPORT lspsTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/lsps/sim DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/lsps)
install(DIRECTORY ${LSPS_NAO_DATA_SOURCE_DIR}/ DESTINATION ${CMAKE_INSTALL_DATADIR}/lsps/nao)
