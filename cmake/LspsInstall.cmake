# Installed CMake package: a control stack does find_package(lsps) and links lsps::rt (and the rest).
include(CMakePackageConfigHelpers)
# lsps::sim links Simbody privately (a static library): its users need Simbody's targets too.
if(TARGET lsps_sim_nao)
  set(LSPS_EXPORTS_SIM ON)
else()
  set(LSPS_EXPORTS_SIM OFF)
endif()
install(EXPORT lspsTargets NAMESPACE lsps:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lsps)
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/lspsConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/lspsConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lsps)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/lspsConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/lspsConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/lspsConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lsps)
