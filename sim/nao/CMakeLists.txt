# sim/nao: the Simbody NAO H25 plant, the plant bus, the one-leg-stand task, the filmstrip.
if(NOT TARGET lsps_hal)
  message(STATUS "sim/nao is not built: it needs hal/ (LSPS_BUILD_HAL)")
  return()
endif()
find_package(Simbody REQUIRED CONFIG)
find_package(Threads REQUIRED)

set(LSPS_NAO_DATA_SOURCE_DIR ${PROJECT_SOURCE_DIR}/sim/data/nao)
set(LSPS_NAO_DATA_INSTALL_DIR ${CMAKE_INSTALL_FULL_DATADIR}/lsps/nao)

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
target_include_directories(lsps_sim_nao SYSTEM PRIVATE ${Simbody_INCLUDE_DIR})
# Debian built Simbody without NDEBUG: client code with -DNDEBUG has different class layouts and
# crashes in realizeTopology(). Every Simbody-including file is compiled with -UNDEBUG.
target_compile_options(lsps_sim_nao PRIVATE -UNDEBUG)
# -UNDEBUG turns Eigen's index and size checks back on as well; in the stepper's per-step matrix
# code (the implicit contact terms, the 30 x 30 Cholesky) they cost about a tenth of a step. Eigen
# keeps them in Debug builds only, as in the rest of the project.
set(LSPS_SIM_EIGEN_CHECKS $<$<NOT:$<CONFIG:Debug>>:EIGEN_NO_DEBUG>)
target_compile_definitions(lsps_sim_nao PRIVATE ${LSPS_SIM_EIGEN_CHECKS})
target_compile_definitions(lsps_sim_nao PRIVATE
  LSPS_NAO_DATA_DIR="${LSPS_NAO_DATA_SOURCE_DIR}"
  LSPS_NAO_INSTALLED_DATA_DIR="${LSPS_NAO_DATA_INSTALL_DIR}")
target_link_libraries(lsps_sim_nao
  PUBLIC lsps::rt Threads::Threads
  PRIVATE SimTKsimbody SimTKmath SimTKcommon $<BUILD_INTERFACE:lsps_warnings>)
# hal: the offline runner ticks the executor through hal::ControlStep (the RT loop's own per-tick
# glue); nao_can_bus.hpp is the controller's side of the drive emulator's sensor frames.
target_link_libraries(lsps_sim_nao PUBLIC lsps_hal lsps_drive_emulator)
target_compile_features(lsps_sim_nao PUBLIC cxx_std_17)

# For tests that include the internal headers (sim/nao/src): Simbody's include path (cached here,
# as find_package's variables do not reach other folders), -UNDEBUG, Simbody's libraries.
set(LSPS_SIMBODY_INCLUDE_DIR ${Simbody_INCLUDE_DIR} CACHE INTERNAL "Simbody headers, for sim/nao internals")
function(lsps_sim_nao_internal target)
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/sim/nao/src)
  target_include_directories(${target} SYSTEM PRIVATE ${LSPS_SIMBODY_INCLUDE_DIR})
  target_compile_options(${target} PRIVATE -UNDEBUG)
  target_compile_definitions(${target} PRIVATE $<$<NOT:$<CONFIG:Debug>>:EIGEN_NO_DEBUG>)
  target_link_libraries(${target} PRIVATE SimTKsimbody SimTKmath SimTKcommon)
endfunction()

add_subdirectory(tools)

# Installed with the package (find_package(lsps) then links lsps::sim; the config finds Simbody).
install(TARGETS lsps_sim_nao EXPORT lspsTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/lsps/sim DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/lsps)
install(DIRECTORY ${LSPS_NAO_DATA_SOURCE_DIR}/ DESTINATION ${CMAKE_INSTALL_DATADIR}/lsps/nao)
